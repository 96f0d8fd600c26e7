# Tests of the plain libraries (libs/<name>): one folder per library, no DDS.
foreach(child params cdr cloud_io mcap recording synthetic grasp grasp_planner gripper_sim perception cell plc hmi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt AND NOT child IN_LIST VACGRASP_EXCLUDE)
    add_subdirectory(${child})
  endif()
endforeach()
