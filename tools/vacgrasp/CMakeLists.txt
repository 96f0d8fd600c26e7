# The `vacgrasp` executable: main.cc and one file per verb. The verbs are a
# static library too, so tests call them in-process (tests/tools, tests/libs).
# A verb whose library is left out of the build (-DVACGRASP_EXCLUDE=mcap) is
# left out here, by name: record/play/bag need vacgrasp_recording (libs/mcap), solve needs
# vacgrasp_grasp, plan needs vacgrasp_perception (+ the grasp planner).
find_package(CLI11 CONFIG REQUIRED)

add_library(vacgrasp_cli STATIC run.cc run_settings.cc supervisor.cc graph.cc plugins.cc topic.cc)
target_include_directories(vacgrasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vacgrasp_cli PUBLIC vacgrasp_runtime PRIVATE vacgrasp_cdr CLI11::CLI11)
target_compile_options(vacgrasp_cli PRIVATE ${VACGRASP_WARNINGS})

if(TARGET vacgrasp_recording)
  target_sources(vacgrasp_cli PRIVATE record.cc play.cc record_play.cc bag.cc)
  target_link_libraries(vacgrasp_cli PUBLIC vacgrasp_recording vacgrasp_mcap yaml-cpp)
  target_compile_definitions(vacgrasp_cli PUBLIC VACGRASP_CLI_HAS_MCAP=1)
endif()
if(TARGET vacgrasp_grasp)
  target_sources(vacgrasp_cli PRIVATE solve.cc)
  target_link_libraries(vacgrasp_cli PRIVATE vacgrasp_grasp nlohmann_json::nlohmann_json)
  target_compile_definitions(vacgrasp_cli PUBLIC VACGRASP_CLI_HAS_GRASP=1)
endif()
if(TARGET vacgrasp_perception_io AND TARGET vacgrasp_perception_params)
  target_sources(vacgrasp_cli PRIVATE plan.cc)
  target_link_libraries(vacgrasp_cli PRIVATE vacgrasp_perception vacgrasp_perception_io vacgrasp_perception_params
    opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json yaml-cpp)
  target_include_directories(vacgrasp_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(vacgrasp_cli PUBLIC VACGRASP_CLI_HAS_PLAN=1)
  if(TARGET vacgrasp_grasp_planner AND TARGET vacgrasp_perception_msgs)
    # Grasps through the one planner the solver components use.
    target_link_libraries(vacgrasp_cli PRIVATE vacgrasp_grasp_planner vacgrasp_perception_msgs)
    target_compile_definitions(vacgrasp_cli PRIVATE VACGRASP_PLAN_HAS_GRASP=1)
  endif()
endif()

add_executable(vacgrasp main.cc)
target_link_libraries(vacgrasp PRIVATE vacgrasp_cli)
target_compile_options(vacgrasp PRIVATE ${VACGRASP_WARNINGS})
install(TARGETS vacgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
