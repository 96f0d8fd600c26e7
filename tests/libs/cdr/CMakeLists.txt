# libs/cdr: the omgidl parser and the schema-driven CDR decoder/printer.
include(GoogleTest)
add_executable(vacgrasp_cdr_tests cdr_idl_test.cc)
target_link_libraries(vacgrasp_cdr_tests PRIVATE vacgrasp_cdr GTest::gtest_main)
target_include_directories(vacgrasp_cdr_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/mcap)  # test_support.hpp (CDR encoder)
target_compile_definitions(vacgrasp_cdr_tests PRIVATE VACGRASP_IDL_DIR="${PROJECT_SOURCE_DIR}/idl")
target_compile_options(vacgrasp_cdr_tests PRIVATE ${VACGRASP_WARNINGS})
# Known bytes from the fastddsgen classes: the hand encoder and the decoder agree with the codec.
target_sources(vacgrasp_cdr_tests PRIVATE cdr_fastcdr_test.cc)
target_link_libraries(vacgrasp_cdr_tests PRIVATE vacgrasp_msgs)
gtest_discover_tests(vacgrasp_cdr_tests DISCOVERY_TIMEOUT 30)
