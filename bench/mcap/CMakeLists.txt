# MCAP benchmarks (not run by `make test`; bench/run_all.sh runs them).
add_executable(vacgrasp_mcap_writer_bench mcap_writer_bench.cc)
target_link_libraries(vacgrasp_mcap_writer_bench PRIVATE vacgrasp_mcap)
target_compile_options(vacgrasp_mcap_writer_bench PRIVATE ${VACGRASP_WARNINGS})
