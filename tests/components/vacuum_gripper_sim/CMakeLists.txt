if(NOT TARGET vacgrasp_plugin_vacuum_gripper_sim)
  return()  # left out with what it needs (VACGRASP_EXCLUDE)
endif()
vacgrasp_component_test(NAME vacuum_gripper_sim_test SOURCES vacuum_gripper_sim_test.cc PLUGINS vacuum_gripper_sim)
# Commanded mode (GRIP/LIFT/RELEASE on the true objects of a scene or the truth topic).
vacgrasp_component_test(NAME vacuum_gripper_sim_command_test SOURCES vacuum_gripper_sim_command_test.cc
  PLUGINS vacuum_gripper_sim LIBS vacgrasp_synthetic)
