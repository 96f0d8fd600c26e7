# The HMI benchmarks (not run by `make test`; bench/run_all.sh runs run.sh, which
# runs hmi_bench.mjs, and vacgrasp_hmi_work_bench).
vacgrasp_requires(vacgrasp_hmi vacgrasp_cloud_io)
add_executable(vacgrasp_hmi_work_bench hmi_work_bench.cc)
target_link_libraries(vacgrasp_hmi_work_bench PRIVATE vacgrasp_hmi vacgrasp_cloud_io)
target_compile_definitions(vacgrasp_hmi_work_bench PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(vacgrasp_hmi_work_bench PRIVATE ${VACGRASP_WARNINGS})
