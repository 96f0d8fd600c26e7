cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's CMake config (through VTK) needs MPI::MPI_C on Debian 12.
project(vacgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(VACGRASP_BUILD_TESTS "Build the test suite" ON)
option(VACGRASP_BUILD_BENCH "Build the benchmarks" ON)

include(GNUInstallDirs)
include(CTest)

# Plugins (component shared libraries) land in one folder of the build tree so
# the runtime finds them there without installation.
set(VACGRASP_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/plugins)
set(VACGRASP_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/vacgrasp/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Installed binaries find our libraries relative to themselves: bin/ -> lib/,
# lib/vacgrasp/plugins/ -> lib/.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")

# A developer's ccache, when installed, makes rebuilds (and builds in other git
# worktrees) cheap. CI installs none, so nothing depends on it.
find_program(VACGRASP_CCACHE ccache)
if(VACGRASP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${VACGRASP_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VACGRASP_CCACHE})
endif()

# Our own code is warning-clean; third-party headers are included as SYSTEM.
set(VACGRASP_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(MPI COMPONENTS C QUIET)   # see the note at project()
find_package(PCL REQUIRED COMPONENTS common io kdtree search sample_consensus segmentation filters surface features)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
if(VACGRASP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Adds every immediate sub-folder of DIR that has a CMakeLists.txt, in name
# order, so a new component or library needs no edit here.
# VACGRASP_EXCLUDE: folder names to leave out (e.g. -DVACGRASP_EXCLUDE="perception;mcap"),
# for working on one part while another is broken.
set(VACGRASP_EXCLUDE "" CACHE STRING "sub-folders of libs/components/tests/bench to skip")
function(vacgrasp_add_subdirs dir)
  file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt AND NOT child IN_LIST VACGRASP_EXCLUDE)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

add_subdirectory(idl)
add_subdirectory(runtime)
vacgrasp_add_subdirs(libs)
vacgrasp_add_subdirs(components)
add_subdirectory(tools/vacgrasp)
# Example configuration (grippers, cells, materials, graphs, demo frames),
# the docs and the systemd unit, for deployment (docs/deploy.md).
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vacgrasp/config)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES deploy/systemd/vacgrasp@.service DESTINATION ${CMAKE_INSTALL_DATADIR}/vacgrasp/systemd)

if(VACGRASP_BUILD_TESTS)
  enable_testing()
  vacgrasp_add_subdirs(tests)
endif()
if(VACGRASP_BUILD_BENCH)
  vacgrasp_add_subdirs(bench)
endif()
