add_executable(vacgrasp_grasp_bench grasp_bench.cc)
target_link_libraries(vacgrasp_grasp_bench PRIVATE vacgrasp_grasp vacgrasp_allocator)
target_compile_options(vacgrasp_grasp_bench PRIVATE ${VACGRASP_WARNINGS})

# The planner on 1/5/20-object estimates, sequential against the worker pool.
add_executable(vacgrasp_planner_bench planner_bench.cc)
target_link_libraries(vacgrasp_planner_bench PRIVATE vacgrasp_grasp_planner vacgrasp_allocator)
target_compile_options(vacgrasp_planner_bench PRIVATE ${VACGRASP_WARNINGS})
