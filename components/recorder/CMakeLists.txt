# Needs libs/mcap; left out with it (-DVACGRASP_EXCLUDE=mcap).
if(TARGET vacgrasp_mcap)
  vacgrasp_add_component(NAME recorder SOURCES recorder.cc LIBS vacgrasp_mcap)
endif()
