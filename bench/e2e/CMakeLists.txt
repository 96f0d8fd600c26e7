# The end-to-end benchmark (bench/run_all.sh runs it): needs the camera,
# perception and solver plugins and the vacgrasp executable it starts.
add_executable(vacgrasp_e2e_bench e2e_bench.cc)
target_link_libraries(vacgrasp_e2e_bench PRIVATE vacgrasp_runtime)
target_compile_options(vacgrasp_e2e_bench PRIVATE ${VACGRASP_WARNINGS})
foreach(dep vacgrasp vacgrasp_plugin_synthetic_sensor vacgrasp_plugin_perception vacgrasp_plugin_grasp_solver_ipopt
            vacgrasp_plugin_grasp_solver_lp)
  if(TARGET ${dep})
    add_dependencies(vacgrasp_e2e_bench ${dep})
  endif()
endforeach()
