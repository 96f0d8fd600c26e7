if(TARGET vacgrasp_plugin_synthetic_sensor)
  vacgrasp_component_test(NAME synthetic_sensor_test SOURCES synthetic_sensor_test.cc PLUGINS synthetic_sensor
    LIBS vacgrasp_synthetic)
endif()
