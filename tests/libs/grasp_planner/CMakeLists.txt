# libs/grasp_planner: ObjectEstimate -> ranked GraspCommand (the one planner of
# the solver components and `vacgrasp plan`), no DDS.
include(GoogleTest)
foreach(t planner_test merged_grasp_test parallel_planner_test)
  add_executable(vacgrasp_grasp_${t} ${t}.cc)
  target_link_libraries(vacgrasp_grasp_${t} PRIVATE vacgrasp_grasp_planner Eigen3::Eigen GTest::gtest_main)
  target_compile_options(vacgrasp_grasp_${t} PRIVATE ${VACGRASP_WARNINGS})
  target_compile_definitions(vacgrasp_grasp_${t} PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(vacgrasp_grasp_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/libs/grasp)  # fixtures.hpp
  gtest_discover_tests(vacgrasp_grasp_${t} DISCOVERY_TIMEOUT 60)
endforeach()
