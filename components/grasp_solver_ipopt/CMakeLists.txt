# Same component as grasp_solver_lp with the Ipopt solver; the shared glue
# (vacgrasp_grasp_planner) is defined in components/grasp_solver_lp.
vacgrasp_add_component(NAME grasp_solver_ipopt SOURCES grasp_solver_ipopt.cc LIBS vacgrasp_grasp_planner)
