vacgrasp_add_component(NAME player SOURCES player.cc LIBS vacgrasp_recording)
