vacgrasp_add_component(NAME recorder SOURCES recorder.cc LIBS vacgrasp_recording)
