# vacgrasp::testing: the component test harness (vacgrasp/testing/harness.hpp).
# Installed with the SDK so out-of-tree component authors test the same way.
add_library(vacgrasp_testing SHARED src/harness.cc)
add_library(vacgrasp::testing ALIAS vacgrasp_testing)
target_include_directories(vacgrasp_testing PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The runtime for its plugin loader only (same search path as `vacgrasp run`).
target_link_libraries(vacgrasp_testing PUBLIC vacgrasp_sdk PRIVATE vacgrasp_runtime)
target_compile_options(vacgrasp_testing PRIVATE ${VACGRASP_WARNINGS})
set_target_properties(vacgrasp_testing PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME testing)

install(TARGETS vacgrasp_testing EXPORT vacgrasp-targets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/vacgrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
