# MCAP benchmarks (not run by `make test`; bench/run_all.sh runs them).
add_executable(vacgrasp_mcap_writer_bench mcap_writer_bench.cc)
target_link_libraries(vacgrasp_mcap_writer_bench PRIVATE vacgrasp_mcap vacgrasp_cloud_io)
target_compile_options(vacgrasp_mcap_writer_bench PRIVATE ${VACGRASP_WARNINGS})

if(TARGET vacgrasp_runtime)
  foreach(b mcap_record_bench mcap_play_bench)
    add_executable(vacgrasp_${b} ${b}.cc)
    target_link_libraries(vacgrasp_${b} PRIVATE vacgrasp_mcap vacgrasp_recording vacgrasp_runtime)
    target_compile_options(vacgrasp_${b} PRIVATE ${VACGRASP_WARNINGS})
    target_compile_definitions(vacgrasp_${b} PRIVATE VACGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins")
    add_dependencies(vacgrasp_${b} vacgrasp_plugin_recorder vacgrasp_plugin_player)
    if(TARGET vacgrasp_plugin_bench_cloud_source)  # defined in tests/mcap/plugins
      add_dependencies(vacgrasp_${b} vacgrasp_plugin_bench_cloud_source)
    endif()
  endforeach()
endif()
