add_executable(vacgrasp_synthetic_tests
  synthetic_camera_test.cc
  scene_file_test.cc)
target_link_libraries(vacgrasp_synthetic_tests PRIVATE vacgrasp_synthetic GTest::gtest_main)
target_compile_options(vacgrasp_synthetic_tests PRIVATE ${VACGRASP_WARNINGS})
target_compile_definitions(vacgrasp_synthetic_tests PRIVATE
  VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(vacgrasp_synthetic_tests DISCOVERY_TIMEOUT 60)

# The component inside the real runtime (needs the vacgrasp executable and plugins).
if(TARGET vacgrasp AND TARGET vacgrasp_plugin_synthetic_sensor AND TARGET vacgrasp_plugin_console_printer)
  add_executable(vacgrasp_synthetic_sensor_tests synthetic_sensor_test.cc)
  target_link_libraries(vacgrasp_synthetic_sensor_tests PRIVATE vacgrasp_synthetic nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(vacgrasp_synthetic_sensor_tests PRIVATE
    VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VACGRASP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
    VACGRASP_EXE="$<TARGET_FILE:vacgrasp>")
  add_dependencies(vacgrasp_synthetic_sensor_tests vacgrasp vacgrasp_plugin_synthetic_sensor
    vacgrasp_plugin_console_printer)
  gtest_discover_tests(vacgrasp_synthetic_sensor_tests PROPERTIES TIMEOUT 60)
endif()
