add_executable(vacgrasp_grasp_tests
  closed_form_test.cc
  solver_test.cc
  reasons_test.cc
  problem_file_test.cc
  seal_check_test.cc
  lp_sweep_test.cc
)
target_link_libraries(vacgrasp_grasp_tests PRIVATE vacgrasp_grasp nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_options(vacgrasp_grasp_tests PRIVATE ${VACGRASP_WARNINGS})
target_compile_definitions(vacgrasp_grasp_tests PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(vacgrasp_grasp_tests DISCOVERY_TIMEOUT 60)

# The 500-problem solver agreement runs in its own binary, in 5 shards.
add_executable(vacgrasp_grasp_agreement_tests agreement_test.cc)
target_link_libraries(vacgrasp_grasp_agreement_tests PRIVATE vacgrasp_grasp GTest::gtest_main)
target_compile_options(vacgrasp_grasp_agreement_tests PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(vacgrasp_grasp_agreement_tests DISCOVERY_TIMEOUT 60)
# The planner over these solvers: tests/libs/grasp_planner.
