vacgrasp_add_component(NAME file_sensor SOURCES file_sensor.cc LIBS vacgrasp_cloud_io)
