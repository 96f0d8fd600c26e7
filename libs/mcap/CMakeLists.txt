# MCAP (https://mcap.dev/spec) files: writer, reader, recovery. The recorder and
# player policies over them are libs/recording. No middleware, no CLI.
vacgrasp_requires(vacgrasp_cdr)
add_library(vacgrasp_mcap
  src/common.cc
  src/compression.cc
  src/writer.cc
  src/reader.cc
  src/verify.cc
)
target_include_directories(vacgrasp_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# zlib for its fast CRC-32 (Debian: zlib1g-dev, already pulled in by PCL/Fast DDS).
find_package(ZLIB REQUIRED)
target_link_libraries(vacgrasp_mcap PUBLIC vacgrasp_cdr PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)
target_compile_options(vacgrasp_mcap PRIVATE ${VACGRASP_WARNINGS})

