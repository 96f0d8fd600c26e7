# vacgrasp_params: typed, located, read-tracked parameter maps over yaml-cpp
# (vacgrasp/params.hpp, ConfigError). Plain C++: the SDK re-exports it to
# components, and libraries read their configuration with it.
add_library(vacgrasp_params SHARED src/params.cc src/config_file.cc)
add_library(vacgrasp::params ALIAS vacgrasp_params)
target_include_directories(vacgrasp_params PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vacgrasp_params PRIVATE yaml-cpp)
target_compile_options(vacgrasp_params PRIVATE ${VACGRASP_WARNINGS})
set_target_properties(vacgrasp_params PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME params)
install(TARGETS vacgrasp_params EXPORT vacgrasp-targets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/vacgrasp/params.hpp include/vacgrasp/config_file.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vacgrasp)
