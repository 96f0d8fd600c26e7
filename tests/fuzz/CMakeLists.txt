# libFuzzer targets for every parser of outside input (`make fuzz`; built only
# with -DVACGRASP_FUZZ=ON and clang, in their own build folder, build-fuzz/).
# Seed corpora: tests/fuzz/corpus/<target>/. Runner: tests/fuzz/run.sh.
if(NOT VACGRASP_FUZZ)
  return()  # an ordinary build (gcc, `make test`) has no fuzz targets
endif()

function(vacgrasp_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cc ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_options(${name} PRIVATE ${VACGRASP_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND VACGRASP_FUZZ_TARGETS ${name})
  set(VACGRASP_FUZZ_TARGETS ${VACGRASP_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

if(TARGET vacgrasp_cloud_io)
  vacgrasp_fuzz_target(fuzz_cloud_io LIBS vacgrasp_cloud_io)
endif()
# The graph loader alone (runtime/src/graph.cc with its header), not the whole
# runtime with its DDS vendors.
vacgrasp_fuzz_target(fuzz_graph SOURCES ${PROJECT_SOURCE_DIR}/runtime/src/graph.cc ${PROJECT_SOURCE_DIR}/runtime/src/clock.cc LIBS vacgrasp_sdk vacgrasp_params yaml-cpp)
target_include_directories(fuzz_graph PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
if(TARGET vacgrasp_synthetic AND TARGET vacgrasp_grasp)
  vacgrasp_fuzz_target(fuzz_config LIBS vacgrasp_params vacgrasp_synthetic vacgrasp_grasp)
  vacgrasp_fuzz_target(fuzz_problem LIBS vacgrasp_grasp)
endif()
if(TARGET vacgrasp_mcap)
  vacgrasp_fuzz_target(fuzz_mcap LIBS vacgrasp_mcap)
endif()
if(TARGET vacgrasp_cdr)
  vacgrasp_fuzz_target(fuzz_cdr LIBS vacgrasp_cdr)
  target_compile_definitions(fuzz_cdr PRIVATE VACGRASP_IDL_DIR="${PROJECT_SOURCE_DIR}/idl")
endif()
if(TARGET vacgrasp_plc)
  vacgrasp_fuzz_target(fuzz_modbus LIBS vacgrasp_plc)
endif()
add_custom_target(fuzz_targets DEPENDS ${VACGRASP_FUZZ_TARGETS})
