foreach(p test_source test_relay test_sink test_bad_abi test_ticker)
  vacgrasp_add_component(NAME ${p} SOURCES ${p}.cc TEST)
endforeach()
