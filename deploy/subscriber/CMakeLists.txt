# vacgrasp_subscriber: what a DDS-capable PLC runtime or HMI panel runs to
# follow a vacgrasp cell. Standalone: Cyclone DDS (cyclonedds-dev, idlc from
# cyclonedds-tools) and our IDL files, nothing else of ours.
#
#   cmake -S deploy/subscriber -B /tmp/sub && cmake --build /tmp/sub
#   /tmp/sub/vacgrasp_subscriber --domain 0 --peer 127.0.0.1
#
# VACGRASP_IDL_DIR: where the .idl files are (default: this repository's idl/;
# an installed vacgrasp has them in share/vacgrasp/idl).
cmake_minimum_required(VERSION 3.16)
project(vacgrasp_subscriber LANGUAGES C)

find_package(CycloneDDS REQUIRED)
set(VACGRASP_IDL_DIR "${CMAKE_CURRENT_LIST_DIR}/../../idl" CACHE PATH "folder of the vacgrasp .idl files")

# case-sensitive: `Header header;` (a member named like its type in another case).
# @final types: XCDR1 on the wire, what Fast DDS speaks too.
# NO_TYPE_INFO: Fast DDS 2.9 endpoints cannot use Cyclone's type information.
idlc_generate(TARGET vacgrasp_subscriber_types
  FILES ${VACGRASP_IDL_DIR}/Common.idl ${VACGRASP_IDL_DIR}/GraspCommand.idl
        ${VACGRASP_IDL_DIR}/VacuumStatus.idl ${VACGRASP_IDL_DIR}/CellStatus.idl
  INCLUDES ${VACGRASP_IDL_DIR}
  FEATURES case-sensitive
  DEFAULT_EXTENSIBILITY final
  NO_TYPE_INFO)

add_executable(vacgrasp_subscriber subscriber.c)
target_link_libraries(vacgrasp_subscriber PRIVATE vacgrasp_subscriber_types CycloneDDS::ddsc)
set_target_properties(vacgrasp_subscriber PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(vacgrasp_subscriber PRIVATE -Wall -Wextra)
endif()
install(TARGETS vacgrasp_subscriber RUNTIME DESTINATION bin)
