# vacgrasp_grasp_planner: ObjectEstimate + gripper config -> ranked GraspCommand
# (RCS poses, pick order, seal check, merged-cluster warnings). The one planner:
# the grasp_solver_lp / grasp_solver_ipopt components and `vacgrasp plan` call it.
vacgrasp_requires(vacgrasp_grasp)
add_library(vacgrasp_grasp_planner STATIC src/grasp_planner.cc)
target_include_directories(vacgrasp_grasp_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_grasp_planner PUBLIC vacgrasp_params vacgrasp_msgs vacgrasp_grasp PRIVATE Eigen3::Eigen)
target_compile_options(vacgrasp_grasp_planner PRIVATE ${VACGRASP_WARNINGS})
