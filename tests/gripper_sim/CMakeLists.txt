include(GoogleTest)

# The model alone: no middleware, exact.
add_executable(vacuum_gripper_test vacuum_gripper_test.cc)
target_link_libraries(vacuum_gripper_test PRIVATE vacgrasp_gripper_sim GTest::gtest_main)
target_compile_options(vacuum_gripper_test PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(vacuum_gripper_test PROPERTIES TIMEOUT 60)

# The component in the runtime over real DDS (domains 176-185, loopback).
add_executable(vacuum_gripper_sim_component_test vacuum_gripper_sim_component_test.cc)
target_link_libraries(vacuum_gripper_sim_component_test PRIVATE vacgrasp_runtime GTest::gtest_main)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)
target_compile_definitions(vacuum_gripper_sim_component_test PRIVATE VACGRASP_PLUGIN_DIR="${VACGRASP_PLUGIN_BUILD_DIR}"
  VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" VACGRASP_EXE="$<TARGET_FILE:vacgrasp>")
target_compile_options(vacuum_gripper_sim_component_test PRIVATE ${VACGRASP_WARNINGS})
add_dependencies(vacuum_gripper_sim_component_test vacgrasp vacgrasp_plugin_vacuum_gripper_sim vacgrasp_plugin_console_printer)
gtest_discover_tests(vacuum_gripper_sim_component_test PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 30)

# Issue 16: faults published, logged, counted; on_fault; a snapshot recorder
# triggered by the fault. The component in the runtime over real DDS (domains 30-36, loopback).
add_executable(gripper_fault_test gripper_fault_test.cc)
target_link_libraries(gripper_fault_test PRIVATE vacgrasp_runtime vacgrasp_mcap GTest::gtest_main)
target_compile_definitions(gripper_fault_test PRIVATE VACGRASP_PLUGIN_DIR="${VACGRASP_PLUGIN_BUILD_DIR}"
  VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
target_compile_options(gripper_fault_test PRIVATE ${VACGRASP_WARNINGS})
add_dependencies(gripper_fault_test vacgrasp_plugin_vacuum_gripper_sim vacgrasp_plugin_recorder)
gtest_discover_tests(gripper_fault_test PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 30)
