# vacgrasp_plc: the PLC bridge's logic (register map, handshake, queue, word
# order, guard), the result block and the Modbus request parser. Pure C++ over
# the message types: no SDK, no DDS, no sockets.
add_library(vacgrasp_plc STATIC src/bridge.cc src/result_block.cc src/modbus_request.cc src/gripper_levels.cc)
target_include_directories(vacgrasp_plc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_plc PUBLIC vacgrasp_msgs PRIVATE yaml-cpp)
target_compile_features(vacgrasp_plc PUBLIC cxx_std_17)
set_target_properties(vacgrasp_plc PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_plc PRIVATE ${VACGRASP_WARNINGS})

# vacgrasp_plc_modbus: the Modbus TCP server on Debian's libmodbus.
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
add_library(vacgrasp_plc_modbus STATIC src/modbus_server.cc)
target_link_libraries(vacgrasp_plc_modbus PUBLIC vacgrasp_plc PRIVATE PkgConfig::MODBUS Threads::Threads)
set_target_properties(vacgrasp_plc_modbus PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_plc_modbus PRIVATE ${VACGRASP_WARNINGS})
