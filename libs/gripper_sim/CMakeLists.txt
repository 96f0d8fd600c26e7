# vacgrasp_gripper_sim: the simulated two-cup vacuum gripper (no middleware, no clock):
# the pressure model and pick automaton (vacuum_gripper), and the commanded
# gripper that judges each grasp on the true objects (commanded_gripper, true_physics:
# MODEL.md section 3 through libs/grasp, the truth from libs/synthetic scenes).
vacgrasp_requires(vacgrasp_grasp vacgrasp_synthetic)
add_library(vacgrasp_gripper_sim STATIC src/vacuum_gripper.cc src/true_physics.cc src/commanded_gripper.cc
            src/messages.cc)
target_include_directories(vacgrasp_gripper_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_gripper_sim PUBLIC vacgrasp_grasp vacgrasp_synthetic vacgrasp_msgs Eigen3::Eigen)
target_compile_features(vacgrasp_gripper_sim PUBLIC cxx_std_17)
set_target_properties(vacgrasp_gripper_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_gripper_sim PRIVATE ${VACGRASP_WARNINGS})
