include(GoogleTest)
set(defs VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  VACGRASP_EXE="$<TARGET_FILE:vacgrasp>")

add_executable(cloud_io_test cloud_io_test.cc)
target_link_libraries(cloud_io_test PRIVATE vacgrasp_cloud_io opencv_imgcodecs opencv_core GTest::gtest_main)
target_compile_definitions(cloud_io_test PRIVATE ${defs})
gtest_discover_tests(cloud_io_test PROPERTIES TIMEOUT 60)
# The component: tests/components/file_sensor (harness), tests/integration/file_sensor_process_test.cc.
