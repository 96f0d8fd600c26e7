# The glue both grasp solver plugins share (also linked by tests/grasp).
add_library(vacgrasp_grasp_planner STATIC grasp_planner.cc)
target_include_directories(vacgrasp_grasp_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vacgrasp_grasp_planner PUBLIC vacgrasp_sdk vacgrasp_grasp PRIVATE Eigen3::Eigen)
target_compile_options(vacgrasp_grasp_planner PRIVATE ${VACGRASP_WARNINGS})

vacgrasp_add_component(NAME grasp_solver_lp SOURCES grasp_solver_lp.cc LIBS vacgrasp_grasp_planner)
