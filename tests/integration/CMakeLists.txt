# Integration tests: real processes, real DDS (loopback, private domains 60-69).
if(TARGET vacgrasp AND TARGET vacgrasp_grasp_planner AND TARGET vacgrasp_perception_io
   AND TARGET vacgrasp_plugin_file_sensor AND TARGET vacgrasp_plugin_perception
   AND TARGET vacgrasp_plugin_grasp_solver_lp AND TARGET vacgrasp_plugin_console_printer)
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
    vacgrasp_plugin_grasp_solver_lp vacgrasp_plugin_console_printer)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)
  include(GoogleTest)
  gtest_discover_tests(plan_vs_graph_test PROPERTIES TIMEOUT 180 DISCOVERY_TIMEOUT 30)
endif()
