# libs/cloud_io: PCD, PLY and 16-bit depth PNG files, their limits and errors.
include(GoogleTest)
add_executable(cloud_io_test cloud_io_test.cc)
target_link_libraries(cloud_io_test PRIVATE vacgrasp_cloud_io opencv_imgcodecs opencv_core GTest::gtest_main)

gtest_discover_tests(cloud_io_test PROPERTIES TIMEOUT 60)
