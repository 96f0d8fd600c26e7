# Cloud file reading (PCD, PLY, 16-bit depth PNG) shared by file_sensor and the tools.
add_library(vacgrasp_cloud_io STATIC src/cloud_io.cc)
target_include_directories(vacgrasp_cloud_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vacgrasp_cloud_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(vacgrasp_cloud_io PRIVATE pcl_io pcl_common opencv_imgcodecs opencv_core yaml-cpp vacgrasp_params)
target_compile_options(vacgrasp_cloud_io PRIVATE ${VACGRASP_WARNINGS})
