# An out-of-tree component, built only against the installed vacgrasp SDK.
cmake_minimum_required(VERSION 3.22)
project(vacgrasp_example_component LANGUAGES CXX)
find_package(vacgrasp REQUIRED)
vacgrasp_add_component(NAME example_ticker SOURCES example_ticker.cc)

# Its test, on the installed harness (vacgrasp::testing), when GTest is there.
find_package(GTest QUIET)
if(GTest_FOUND)
  add_executable(example_ticker_test example_ticker_test.cc)
  target_link_libraries(example_ticker_test PRIVATE vacgrasp::testing GTest::gtest_main)
  target_compile_definitions(example_ticker_test PRIVATE EXAMPLE_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(example_ticker_test vacgrasp_plugin_example_ticker)
endif()
