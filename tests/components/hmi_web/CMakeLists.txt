vacgrasp_component_test(NAME hmi_web_test SOURCES hmi_web_test.cc PLUGINS hmi_web LIBS PkgConfig::HTTPLIB)
