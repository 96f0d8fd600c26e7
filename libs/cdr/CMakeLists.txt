# vacgrasp_cdr: an omgidl parser and a CDR decoder driven by it (print as text
# or JSON, compare, read one field). Plain C++: no SDK, no DDS, no file format.
# libs/mcap (recordings), the CLI (topic echo, bag) and the console_printer
# component all print messages through it, so they print them alike.
add_library(vacgrasp_cdr STATIC src/idl.cc src/cdr.cc)
target_include_directories(vacgrasp_cdr PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(vacgrasp_cdr PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_cdr PRIVATE ${VACGRASP_WARNINGS})
