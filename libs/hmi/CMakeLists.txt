# vacgrasp_hmi: the operator's and the engineer's live views, as plain C++ over
# the message types: the web page's view model (cell_view), its HTTP server
# and event fan-out (cpp-httplib), and the Foxglove WebSocket protocol with the
# derived well-known messages (websocketpp + standalone asio). No SDK, no DDS:
# components/hmi_web and components/foxglove_bridge are the glue.
vacgrasp_requires(vacgrasp_cell)  # the cycle's state and code names
set(web_files ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/hmi.js
              ${CMAKE_CURRENT_SOURCE_DIR}/web/hmi.css)
set(schema_dir ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_schemas)
set(schema_files ${schema_dir}/foxglove.PointCloud.json ${schema_dir}/foxglove.SceneUpdate.json
                 ${schema_dir}/foxglove.FrameTransforms.json)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/assets.cc "-DFILES=${web_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${web_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake VERBATIM)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/schemas.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/schemas.cc -DDIR=${schema_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  DEPENDS ${schema_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake VERBATIM)

# Debian builds cpp-httplib as a shared library (libcpp-httplib.so) with its
# OpenSSL, zlib and brotli options: its pkg-config file carries them.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_path(VACGRASP_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(VACGRASP_ASIO_INCLUDE asio.hpp REQUIRED)

add_library(vacgrasp_hmi STATIC
  src/cell_view.cc src/event_hub.cc src/web_server.cc
  src/foxglove_protocol.cc src/foxglove_derived.cc src/foxglove_server.cc
  ${CMAKE_CURRENT_BINARY_DIR}/assets.cc ${CMAKE_CURRENT_BINARY_DIR}/schemas.cc)
target_include_directories(vacgrasp_hmi PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(vacgrasp_hmi SYSTEM PRIVATE ${VACGRASP_WEBSOCKETPP_INCLUDE}
  ${VACGRASP_ASIO_INCLUDE})
target_link_libraries(vacgrasp_hmi PUBLIC vacgrasp_msgs vacgrasp_cell nlohmann_json::nlohmann_json PRIVATE PkgConfig::HTTPLIB Threads::Threads)
set_target_properties(vacgrasp_hmi PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_hmi PRIVATE ${VACGRASP_WARNINGS})
