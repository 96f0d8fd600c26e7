if(TARGET vacgrasp_plugin_cell_controller)
  vacgrasp_component_test(NAME cell_controller_test SOURCES cell_controller_test.cc PLUGINS cell_controller)
endif()
