# libs/params: typed, located, read-tracked parameters and ConfigError.
include(GoogleTest)
add_executable(params_test params_test.cc)
target_link_libraries(params_test PRIVATE vacgrasp_params GTest::gtest_main)
target_compile_options(params_test PRIVATE ${VACGRASP_WARNINGS})
gtest_discover_tests(params_test PROPERTIES TIMEOUT 60)
