# vacgrasp_gripper_sim: the simulated two-cup vacuum gripper (no middleware, no clock).
add_library(vacgrasp_gripper_sim STATIC src/vacuum_gripper.cc)
target_include_directories(vacgrasp_gripper_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(vacgrasp_gripper_sim PUBLIC cxx_std_17)
set_target_properties(vacgrasp_gripper_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_gripper_sim PRIVATE ${VACGRASP_WARNINGS})
