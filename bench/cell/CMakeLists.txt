# The closed pick cycle's success rate and the paper's Tables II/III (bench/run_all.sh).
if(TARGET vacgrasp_cell AND TARGET vacgrasp_gripper_sim AND TARGET vacgrasp_perception_params
   AND TARGET vacgrasp_perception_msgs AND TARGET vacgrasp_grasp_planner)
  add_executable(vacgrasp_pick_success_bench pick_success_bench.cc)
  target_link_libraries(vacgrasp_pick_success_bench PRIVATE vacgrasp_cell vacgrasp_gripper_sim vacgrasp_perception_params
    vacgrasp_perception_msgs vacgrasp_grasp_planner vacgrasp_synthetic)
  target_include_directories(vacgrasp_pick_success_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/libs/perception)  # synthetic_cloud.hpp
  target_compile_options(vacgrasp_pick_success_bench PRIVATE ${VACGRASP_WARNINGS})
  target_compile_definitions(vacgrasp_pick_success_bench PRIVATE VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
