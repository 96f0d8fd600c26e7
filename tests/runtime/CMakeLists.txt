# The runtime core: graph, plugin loading, executor, queues, health, clock,
# describe, the transports, the harness. Several processes and cross-vendor
# runs: tests/integration/. The test plugins (plugins/) serve both.
add_subdirectory(plugins)

set(runtime_test_defs
  VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  VACGRASP_EXE="$<TARGET_FILE:vacgrasp>"
  VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)

include(GoogleTest)
function(vacgrasp_runtime_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE vacgrasp_runtime GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE ${runtime_test_defs})
  target_compile_options(${name} PRIVATE ${VACGRASP_WARNINGS})
  add_dependencies(${name} vacgrasp vacgrasp_plugin_test_source vacgrasp_plugin_test_relay
    vacgrasp_plugin_test_sink vacgrasp_plugin_test_bad_abi vacgrasp_plugin_test_faulty
    vacgrasp_plugin_test_null_name vacgrasp_plugin_test_null_create vacgrasp_plugin_test_bad_entry
    vacgrasp_plugin_test_wild_info)
  gtest_discover_tests(${name} PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} DISCOVERY_TIMEOUT 30)
endfunction()

vacgrasp_runtime_test(graph_test)
vacgrasp_runtime_test(runtime_test)
vacgrasp_runtime_test(plugin_loader_test)
vacgrasp_runtime_test(failure_test)
vacgrasp_runtime_test(input_queue_test)
vacgrasp_runtime_test(health_test)
vacgrasp_runtime_test(cyclonedds_transport_test)
vacgrasp_runtime_test(pull_reader_test)
# Links Fast DDS itself: its test transport makes the writer that loses a sample.
vacgrasp_runtime_test(pull_reader_fastdds_test fastrtps fastcdr)
vacgrasp_runtime_test(clock_test)
vacgrasp_runtime_test(cpu_priority_test)
add_dependencies(cpu_priority_test vacgrasp_plugin_test_threads)
add_dependencies(clock_test vacgrasp_plugin_test_ticker)
if(TARGET vacgrasp_plugin_recorder)  # the recorder and player need libs/mcap
  vacgrasp_runtime_test(inproc_transport_test)
  vacgrasp_runtime_test(harness_test vacgrasp_testing vacgrasp_mcap)
  add_dependencies(inproc_transport_test vacgrasp_plugin_recorder vacgrasp_plugin_player)
  add_dependencies(harness_test vacgrasp_plugin_recorder vacgrasp_plugin_player vacgrasp_plugin_console_printer)
endif()

# The IDL must stay compilable by Cyclone's idlc unchanged (a later backend
# generates its C types from the same files).
find_program(IDLC idlc)
if(IDLC)
  add_test(NAME Idl.EveryTopicFileCompilesWithCycloneIdlcUnchanged
    COMMAND sh -c "set -e; out=${CMAKE_BINARY_DIR}/test_tmp/idlc; rm -rf $out; mkdir -p $out; cd $out; for f in ${PROJECT_SOURCE_DIR}/idl/*.idl; do ${IDLC} -f case-sensitive -I ${PROJECT_SOURCE_DIR}/idl $f; done; test -f $out/GraspCommand.h && test -f $out/PointCloud.c")
endif()

# `plugins --describe` runs real component plugins.
if(TARGET vacgrasp_plugin_vacuum_gripper_sim AND TARGET vacgrasp_plugin_grasp_solver_lp)
  vacgrasp_runtime_test(describe_test nlohmann_json::nlohmann_json)
  add_dependencies(describe_test vacgrasp_plugin_vacuum_gripper_sim vacgrasp_plugin_grasp_solver_lp)
endif()
