vacgrasp_add_component(NAME vacuum_gripper_sim SOURCES vacuum_gripper_sim.cc commanded_mode.cc
                       LIBS vacgrasp_gripper_sim)
