vacgrasp_add_component(NAME hmi_web SOURCES hmi_web.cc LIBS vacgrasp_hmi)
