# Perception tests: every stage against analytic shapes, the bad inputs, the
# (`vacgrasp plan`: tests/tools), and (when ../shared/data/real exists) the real scans.
include(GoogleTest)
add_executable(vacgrasp_perception_tests
  segmentation_test.cc
  estimation_test.cc
  config_test.cc
  real_data_test.cc
  internals_test.cc
  side_wall_test.cc
  surface_fragment_test.cc
  resting_join_test.cc
  band_join_test.cc
  visible_top_test.cc
  regrid_test.cc
  occlusion_join_grid_test.cc
  organized_clusters_test.cc
  merge_check_test.cc
  table_plane_test.cc)
target_link_libraries(vacgrasp_perception_tests PRIVATE vacgrasp_perception vacgrasp_perception_io
  nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs GTest::gtest_main)
target_include_directories(vacgrasp_perception_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# internals_test.cc: the library's private helpers (src/internal.hpp), tested on their own.
target_include_directories(vacgrasp_perception_tests PRIVATE ${CMAKE_SOURCE_DIR}/libs/perception/src)
target_compile_definitions(vacgrasp_perception_tests PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(vacgrasp_perception_tests PRIVATE ${VACGRASP_WARNINGS})
if(TARGET vacgrasp_perception_params)
  target_link_libraries(vacgrasp_perception_tests PRIVATE vacgrasp_perception_params)
  target_compile_definitions(vacgrasp_perception_tests PRIVATE VACGRASP_TEST_HAS_PARAMS=1)
endif()
gtest_discover_tests(vacgrasp_perception_tests DISCOVERY_TIMEOUT 60)
if(TARGET vacgrasp_grasp_planner)
  target_compile_definitions(vacgrasp_perception_tests PRIVATE VACGRASP_TEST_HAS_GRASP=1)
endif()

# Touching objects on synthetic scenes (libs/synthetic) and the mOSD scans: own
# binary so it stays under 20 s.
if(TARGET vacgrasp_synthetic)
  add_executable(vacgrasp_perception_touching_tests touching_objects_test.cc occlusion_join_test.cc)
  target_link_libraries(vacgrasp_perception_touching_tests PRIVATE vacgrasp_perception vacgrasp_perception_io
    vacgrasp_synthetic GTest::gtest_main)
  target_include_directories(vacgrasp_perception_touching_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(vacgrasp_perception_touching_tests PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(vacgrasp_perception_touching_tests PRIVATE ${VACGRASP_WARNINGS})
  gtest_discover_tests(vacgrasp_perception_touching_tests DISCOVERY_TIMEOUT 60)
endif()
# Mixed (flying) pixels on frames of the synthetic ToF and structured-light cameras.
if(TARGET vacgrasp_synthetic)
  add_executable(vacgrasp_perception_edge_tests mixed_pixels_test.cc)
  target_link_libraries(vacgrasp_perception_edge_tests PRIVATE vacgrasp_perception vacgrasp_synthetic GTest::gtest_main)
  target_compile_options(vacgrasp_perception_edge_tests PRIVATE ${VACGRASP_WARNINGS})
  gtest_discover_tests(vacgrasp_perception_edge_tests DISCOVERY_TIMEOUT 60)
endif()
# Grasps of merged-suspected objects: tests/libs/grasp_planner/merged_grasp_test.cc.
# Threads (WorkerPool): parallel output == sequential output, synthetic and real scenes.
if(TARGET vacgrasp_synthetic)
  add_executable(vacgrasp_perception_threads_tests threads_test.cc)
  target_link_libraries(vacgrasp_perception_threads_tests PRIVATE vacgrasp_perception vacgrasp_perception_io
    vacgrasp_synthetic GTest::gtest_main)
  target_include_directories(vacgrasp_perception_threads_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(vacgrasp_perception_threads_tests PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(vacgrasp_perception_threads_tests PRIVATE ${VACGRASP_WARNINGS})
  gtest_discover_tests(vacgrasp_perception_threads_tests DISCOVERY_TIMEOUT 60)
endif()
# Geometry at edges: thin objects' widths and the lying cylinder against multipath, on
# every synthetic camera model (issue 13).
if(TARGET vacgrasp_synthetic)
  add_executable(vacgrasp_perception_thin_tests thin_objects_test.cc)
  target_link_libraries(vacgrasp_perception_thin_tests PRIVATE vacgrasp_perception vacgrasp_synthetic GTest::gtest_main)
  target_include_directories(vacgrasp_perception_thin_tests PRIVATE ${CMAKE_SOURCE_DIR}/libs/perception/src)
  target_compile_definitions(vacgrasp_perception_thin_tests PRIVATE VACGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(vacgrasp_perception_thin_tests PRIVATE ${VACGRASP_WARNINGS})
  gtest_discover_tests(vacgrasp_perception_thin_tests DISCOVERY_TIMEOUT 60)
endif()
