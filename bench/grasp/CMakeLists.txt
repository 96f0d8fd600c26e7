add_executable(vacgrasp_grasp_bench grasp_bench.cc)
target_link_libraries(vacgrasp_grasp_bench PRIVATE vacgrasp_grasp vacgrasp_allocator)
target_compile_options(vacgrasp_grasp_bench PRIVATE ${VACGRASP_WARNINGS})

# The planner on 1/5/20-object estimates, sequential against the worker pool.
add_executable(vacgrasp_planner_bench planner_bench.cc)
target_link_libraries(vacgrasp_planner_bench PRIVATE vacgrasp_grasp_planner vacgrasp_allocator)
target_compile_options(vacgrasp_planner_bench PRIVATE ${VACGRASP_WARNINGS})

# The planner on what perception publishes for the e2e scenes (seal check on the
# measured points): CPU per object, and --dump for before/after comparisons.
if(TARGET vacgrasp_perception_params AND TARGET vacgrasp_perception_msgs AND TARGET vacgrasp_synthetic)
  add_executable(vacgrasp_planner_scene_bench planner_scene_bench.cc)
  target_link_libraries(vacgrasp_planner_scene_bench PRIVATE vacgrasp_grasp_planner vacgrasp_perception_params vacgrasp_perception_msgs
                                                             vacgrasp_synthetic vacgrasp_allocator)
  target_include_directories(vacgrasp_planner_scene_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/libs/perception)  # synthetic_cloud.hpp
  target_compile_options(vacgrasp_planner_scene_bench PRIVATE ${VACGRASP_WARNINGS})
  target_compile_definitions(vacgrasp_planner_scene_bench PRIVATE VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Every answer of the solvers and the planner on the grasp test problems, to
# diff before and after a change that must not change results.
add_executable(vacgrasp_planner_dump planner_dump.cc)
target_link_libraries(vacgrasp_planner_dump PRIVATE vacgrasp_grasp_planner Eigen3::Eigen)
target_compile_options(vacgrasp_planner_dump PRIVATE ${VACGRASP_WARNINGS})
target_compile_definitions(vacgrasp_planner_dump PRIVATE VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
