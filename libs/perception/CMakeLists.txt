# Perception algorithms (no middleware). PCL / OpenCV only inside .cc files.
add_library(vacgrasp_perception STATIC
  src/config.cc
  src/segment.cc
  src/organized_clusters.cc
  src/merge_check.cc
  src/occlusion_join.cc
  src/side_wall.cc
  src/surface_fragment.cc
  src/resting_join.cc
  src/band_join.cc
  src/segment_pcl.cc
  src/estimate.cc
  src/cluster_geometry.cc
  src/mixed_pixels.cc
  src/regrid.cc
  src/worker_pool.cc)
target_include_directories(vacgrasp_perception PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_perception PUBLIC Eigen3::Eigen Threads::Threads PRIVATE yaml-cpp vacgrasp_params ${PCL_LIBRARIES})
target_include_directories(vacgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(vacgrasp_perception PRIVATE ${PCL_DEFINITIONS})
target_compile_options(vacgrasp_perception PRIVATE ${VACGRASP_WARNINGS})

# config_from_params: the components' and the CLI's parameter maps (libs/params).
add_library(vacgrasp_perception_params STATIC src/config_params.cc)
target_link_libraries(vacgrasp_perception_params PUBLIC vacgrasp_perception vacgrasp_params)
target_compile_options(vacgrasp_perception_params PRIVATE ${VACGRASP_WARNINGS})

# to_message: a SceneEstimate as the vg::ObjectEstimate the perception component
# publishes (and `vacgrasp plan` plans from).
add_library(vacgrasp_perception_msgs STATIC src/to_message.cc)
target_link_libraries(vacgrasp_perception_msgs PUBLIC vacgrasp_perception vacgrasp_msgs)
target_compile_options(vacgrasp_perception_msgs PRIVATE ${VACGRASP_WARNINGS})

# Cloud files: .pcd / .ply (PCL io), 16-bit depth PNG (OpenCV), and `vacgrasp plan`.
vacgrasp_requires(vacgrasp_cloud_io)
add_library(vacgrasp_perception_io STATIC src/cloud_io.cc)
target_link_libraries(vacgrasp_perception_io PUBLIC vacgrasp_perception PRIVATE vacgrasp_cloud_io pcl_io pcl_common)
target_include_directories(vacgrasp_perception_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(vacgrasp_perception_io PRIVATE ${PCL_DEFINITIONS})
target_compile_options(vacgrasp_perception_io PRIVATE ${VACGRASP_WARNINGS})

