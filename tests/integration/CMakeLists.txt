# Components in the real runtime: real DDS participants (loopback, a private
# domain per test), real `vacgrasp` processes, real files. Their behaviour in
# detail is tested on the harness in tests/components/.
include(GoogleTest)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)
set(integration_defs
  VACGRASP_PLUGIN_DIR="${VACGRASP_PLUGIN_BUILD_DIR}"
  VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VACGRASP_EXE="$<TARGET_FILE:vacgrasp>")

# vacgrasp_integration_test(NAME test PLUGINS plugin... [LIBS lib...]): NAME.cc
function(vacgrasp_integration_test)
  cmake_parse_arguments(ARG "" "NAME" "PLUGINS;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_NAME}.cc)
  target_link_libraries(${ARG_NAME} PRIVATE GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${ARG_NAME} PRIVATE ${integration_defs})
  target_compile_options(${ARG_NAME} PRIVATE ${VACGRASP_WARNINGS})
  add_dependencies(${ARG_NAME} vacgrasp)
  foreach(p ${ARG_PLUGINS})
    add_dependencies(${ARG_NAME} vacgrasp_plugin_${p})
  endforeach()
  gtest_discover_tests(${ARG_NAME} PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} DISCOVERY_TIMEOUT 30)
endfunction()

vacgrasp_integration_test(NAME vacuum_gripper_sim_dds_test PLUGINS vacuum_gripper_sim console_printer
  LIBS vacgrasp_runtime)
vacgrasp_integration_test(NAME file_sensor_process_test PLUGINS file_sensor console_printer LIBS vacgrasp_cloud_io)
if(TARGET vacgrasp_plugin_synthetic_sensor)
  vacgrasp_integration_test(NAME synthetic_sensor_process_test PLUGINS synthetic_sensor console_printer
    LIBS vacgrasp_synthetic)
endif()

# The gripper simulator's faults (issue 16) in the real runtime, with a snapshot recorder.
vacgrasp_integration_test(NAME gripper_fault_test PLUGINS vacuum_gripper_sim recorder LIBS vacgrasp_runtime vacgrasp_mcap)

# Graphs split over processes, both vendors, discovery and DDS-Security, on the
# test plugins of tests/runtime/plugins and its test_support.hpp.
foreach(t multiprocess_test cyclonedds_multiprocess_test fastdds_discovery_test fastdds_security_test)
  vacgrasp_integration_test(NAME ${t} PLUGINS test_source test_relay test_sink LIBS vacgrasp_runtime)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
endforeach()

# Fast DDS data sharing of bounded topics (qos.max_sample_bytes) between two
# processes, with a Cyclone reader beside it (domains 159, 160, 227). Its own
# main(): the writer process is the test program again, and each test process
# enters a private network namespace when root (the proof counts loopback bytes).
add_executable(fastdds_data_sharing_test fastdds_data_sharing_test.cc)
target_link_libraries(fastdds_data_sharing_test PRIVATE vacgrasp_runtime GTest::gtest)
target_compile_options(fastdds_data_sharing_test PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(fastdds_data_sharing_test PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 30)

# Fast DDS 2.9's loans (why the transport does not use them, deploy/large-samples.md):
# checks Fast DDS itself, so it links Fast DDS directly (domain 229).
add_executable(fastdds_loans_test fastdds_loans_test.cc)
target_link_libraries(fastdds_loans_test PRIVATE fastrtps fastcdr GTest::gtest)
target_compile_options(fastdds_loans_test PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(fastdds_loans_test PROPERTIES TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# `vacgrasp topic delay` against a publisher with known stamps, both vendors (domains 90-92).
vacgrasp_integration_test(NAME topic_delay_test LIBS vacgrasp_runtime)
target_include_directories(topic_delay_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)

# `vacgrasp plan` and the demo graph give the same grasps for one frame (domain 60).
if(TARGET vacgrasp AND TARGET vacgrasp_grasp_planner AND TARGET vacgrasp_perception_io
   AND TARGET vacgrasp_plugin_file_sensor AND TARGET vacgrasp_plugin_perception
   AND TARGET vacgrasp_plugin_grasp_solver_lp AND TARGET vacgrasp_plugin_grasp_solver_ipopt
   AND TARGET vacgrasp_plugin_console_printer AND TARGET vacgrasp_plugin_vacuum_gripper_sim)
  add_executable(plan_vs_graph_test plan_vs_graph_test.cc)
  target_link_libraries(plan_vs_graph_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(plan_vs_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)  # test_support.hpp
  target_compile_definitions(plan_vs_graph_test PRIVATE
    VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
    VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
    VACGRASP_EXE="$<TARGET_FILE:vacgrasp>"
    VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(plan_vs_graph_test PRIVATE ${VACGRASP_WARNINGS})
  add_dependencies(plan_vs_graph_test vacgrasp vacgrasp_plugin_file_sensor vacgrasp_plugin_perception
    vacgrasp_plugin_grasp_solver_lp vacgrasp_plugin_grasp_solver_ipopt vacgrasp_plugin_console_printer
    vacgrasp_plugin_vacuum_gripper_sim)  # every plugin of config/graphs/vision.yaml
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)
  include(GoogleTest)
  gtest_discover_tests(plan_vs_graph_test PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_180} DISCOVERY_TIMEOUT 30)
endif()

# The closed pick cycle (issue 10): in one process on inproc, and over Fast DDS in two (domain 24).
if(TARGET vacgrasp_plugin_cell_controller AND TARGET vacgrasp_plugin_synthetic_sensor AND TARGET vacgrasp_plugin_perception
   AND TARGET vacgrasp_plugin_grasp_solver_lp AND TARGET vacgrasp_plugin_vacuum_gripper_sim)
  vacgrasp_integration_test(NAME cell_closed_loop_test
    PLUGINS cell_controller synthetic_sensor perception grasp_solver_lp vacuum_gripper_sim)
  target_include_directories(cell_closed_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
endif()

# deploy/subscriber, the standalone C program on Cyclone DDS (built here to
# test it; it needs nothing of ours but the IDL), on live graphs (domains 61, 62); the
# cell graph with the bridge (domain 65, port 15056); two hosts (domain 63, port 15050).
find_package(CycloneDDS QUIET)
find_program(PLC_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(CycloneDDS_FOUND AND PLC_TEST_PYTHON)
  add_subdirectory(${PROJECT_SOURCE_DIR}/deploy/subscriber ${CMAKE_CURRENT_BINARY_DIR}/subscriber)
  set(subscriber_env "VACGRASP_EXE=$<TARGET_FILE:vacgrasp>;VACGRASP_SUBSCRIBER=$<TARGET_FILE:vacgrasp_subscriber>;VACGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET vacgrasp_plugin_file_sensor AND TARGET vacgrasp_plugin_perception AND TARGET vacgrasp_plugin_grasp_solver_lp)
    add_test(NAME PlcSubscriber.DemoGraphLinesSilenceAndLostPublisher
      COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_subscriber_test.py demo)
    set_tests_properties(PlcSubscriber.DemoGraphLinesSilenceAndLostPublisher PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} ENVIRONMENT "${subscriber_env}")
  endif()
  # Two hosts in two network namespaces (root only: skipped otherwise), domain 63, port 15050.
  if(TARGET vacgrasp_plugin_plc_bridge_modbus AND TARGET vacgrasp_plugin_fake_cell_controller)
    add_test(NAME PlcNetns.ModbusCycleAndTopicsCrossTwoHosts
      COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_netns_test.py fake)
    set_tests_properties(PlcNetns.ModbusCycleAndTopicsCrossTwoHosts PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} SKIP_RETURN_CODE 77
      ENVIRONMENT "${subscriber_env};VACGRASP_PLUGIN_PATH=${CMAKE_BINARY_DIR}/test_plugins" RUN_SERIAL TRUE)
  endif()
  # The live cell graph needs the cell controller (issue 10).
  if(TARGET vacgrasp_plugin_cell_controller)
    add_test(NAME PlcCell.TwoJobsThroughTheHandshakeOnTheDemoCell
      COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_cell_test.py)
    set_tests_properties(PlcCell.TwoJobsThroughTheHandshakeOnTheDemoCell PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} ENVIRONMENT "${subscriber_env}")
    add_test(NAME PlcNetns.DemoCellAcrossTwoHosts
      COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_netns_test.py cell)
    set_tests_properties(PlcNetns.DemoCellAcrossTwoHosts PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} SKIP_RETURN_CODE 77
      ENVIRONMENT "${subscriber_env}" RUN_SERIAL TRUE)
    add_test(NAME PlcSubscriber.CellGraphShowsAPlcJob
      COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_subscriber_test.py cell)
    set_tests_properties(PlcSubscriber.CellGraphShowsAPlcJob PROPERTIES TIMEOUT ${VACGRASP_TEST_TIMEOUT_120} ENVIRONMENT "${subscriber_env}")
  endif()
endif()

# Half-open connections: PLCs that vanish without FIN/RST are dropped by keepalive
# and TCP_USER_TIMEOUT and free their slots (root only, ip netns; port 15060).
find_program(PLC_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PLC_TEST_PYTHON AND TARGET vacgrasp_plugin_plc_bridge_modbus AND TARGET vacgrasp_plugin_fake_cell_controller)
  add_test(NAME PlcNetns.VanishedPlcsAreDroppedWithinTheKeepaliveBudgetAndFreeTheirSlots
    COMMAND ${PLC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plc_half_open_test.py)
  set_tests_properties(PlcNetns.VanishedPlcsAreDroppedWithinTheKeepaliveBudgetAndFreeTheirSlots PROPERTIES
    TIMEOUT ${VACGRASP_TEST_TIMEOUT_90} SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
    ENVIRONMENT "VACGRASP_EXE=$<TARGET_FILE:vacgrasp>;VACGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR};VACGRASP_PLUGIN_PATH=${CMAKE_BINARY_DIR}/test_plugins")
endif()

# The operator page (Playwright on Debian's chromium) and the Foxglove bridge
# (the Foxglove reference client) against a running demo cell.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hmi/CMakeLists.txt)
  add_subdirectory(hmi)
endif()
