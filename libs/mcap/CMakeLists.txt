# MCAP (https://mcap.dev/spec) writer/reader/recovery, an omgidl parser and a
# schema-driven CDR decoder, and the `bag` CLI functions. No middleware.
add_library(vacgrasp_mcap
  src/common.cc
  src/compression.cc
  src/writer.cc
  src/reader.cc
  src/idl.cc
  src/cdr.cc
  src/bag_command.cc
  src/recorder.cc
  src/player.cc
  src/cli.cc
)
target_include_directories(vacgrasp_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# zlib for its fast CRC-32 (Debian: zlib1g-dev, already pulled in by PCL/Fast DDS).
find_package(ZLIB REQUIRED)
target_link_libraries(vacgrasp_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)
target_compile_options(vacgrasp_mcap PRIVATE ${VACGRASP_WARNINGS})

# Developer executable until `vacgrasp bag ...` is wired into the main CLI.
add_executable(vacgrasp_bag_dev tools/bag_dev_main.cc)
target_link_libraries(vacgrasp_bag_dev PRIVATE vacgrasp_mcap)
target_compile_options(vacgrasp_bag_dev PRIVATE ${VACGRASP_WARNINGS})
