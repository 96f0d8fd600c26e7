include(GoogleTest)

# The model alone: no middleware, exact. The component: tests/components/vacuum_gripper_sim
# (harness) and tests/integration/vacuum_gripper_sim_dds_test.cc (real DDS).
add_executable(vacuum_gripper_test vacuum_gripper_test.cc)
target_link_libraries(vacuum_gripper_test PRIVATE vacgrasp_gripper_sim GTest::gtest_main)
target_compile_options(vacuum_gripper_test PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(vacuum_gripper_test PROPERTIES TIMEOUT 60)

# Issue 16: faults published, logged, counted; on_fault; a snapshot recorder
# triggered by the fault. The component in the runtime over real DDS (domains 30-36, loopback).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)
add_executable(gripper_fault_test gripper_fault_test.cc)
target_link_libraries(gripper_fault_test PRIVATE vacgrasp_runtime vacgrasp_mcap GTest::gtest_main)
target_compile_definitions(gripper_fault_test PRIVATE VACGRASP_PLUGIN_DIR="${VACGRASP_PLUGIN_BUILD_DIR}"
  VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
target_compile_options(gripper_fault_test PRIVATE ${VACGRASP_WARNINGS})
add_dependencies(gripper_fault_test vacgrasp_plugin_vacuum_gripper_sim vacgrasp_plugin_recorder)
gtest_discover_tests(gripper_fault_test PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 30)
