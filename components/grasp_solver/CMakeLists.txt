# Two plugins from one component class (grasp_solver_component.hpp): they differ
# only by the solver of libs/grasp they hand to libs/grasp_planner.
vacgrasp_add_component(NAME grasp_solver_lp SOURCES grasp_solver_lp.cc LIBS vacgrasp_grasp_planner)
vacgrasp_add_component(NAME grasp_solver_ipopt SOURCES grasp_solver_ipopt.cc LIBS vacgrasp_grasp_planner)
