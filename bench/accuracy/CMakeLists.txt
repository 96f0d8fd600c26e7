# Synthetic-camera benchmarks (run by bench/run_all.sh, not by make test).
add_executable(vacgrasp_bench_render render_speed_bench.cc)
target_link_libraries(vacgrasp_bench_render PRIVATE vacgrasp_synthetic)
target_compile_options(vacgrasp_bench_render PRIVATE ${VACGRASP_WARNINGS})
target_compile_definitions(vacgrasp_bench_render PRIVATE VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Table I reproduction: needs the perception library.
if(TARGET vacgrasp_perception)
  add_executable(vacgrasp_bench_accuracy accuracy_bench.cc)
  target_link_libraries(vacgrasp_bench_accuracy PRIVATE vacgrasp_synthetic vacgrasp_perception)
  target_include_directories(vacgrasp_bench_accuracy PRIVATE ${CMAKE_SOURCE_DIR}/tests/libs/perception)  # synthetic_cloud.hpp
  target_compile_options(vacgrasp_bench_accuracy PRIVATE ${VACGRASP_WARNINGS})
  target_compile_definitions(vacgrasp_bench_accuracy PRIVATE VACGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
