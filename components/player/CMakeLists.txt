# Needs libs/mcap; left out with it (-DVACGRASP_EXCLUDE=mcap).
if(TARGET vacgrasp_mcap)
  vacgrasp_add_component(NAME player SOURCES player.cc LIBS vacgrasp_mcap)
endif()
