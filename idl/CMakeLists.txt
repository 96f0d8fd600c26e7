# Message types: C++ classes generated at build time by fastddsgen from the IDL
# (never committed), plus the CDR codec that components use through
# vacgrasp/messages.hpp, plus the IDL text of each topic (the schema that
# recordings carry).
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(VACGRASP_IDL_FILES Common.idl PointCloud.idl ObjectEstimate.idl GraspCommand.idl VacuumStatus.idl Clock.idl ProcessHealth.idl CellTrigger.idl CellStatus.idl GripperCommand.idl)
set(VACGRASP_TOPIC_TYPES PointCloud ObjectEstimate GraspCommand VacuumStatus Clock ProcessHealth CellTrigger CellStatus GripperCommand)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)

set(idl_paths "")
set(gen_sources "")
set(gen_headers "")
foreach(idl ${VACGRASP_IDL_FILES})
  get_filename_component(base ${idl} NAME_WE)
  list(APPEND idl_paths ${CMAKE_CURRENT_SOURCE_DIR}/${idl})
  list(APPEND gen_sources ${gen_dir}/${base}.cxx)
  list(APPEND gen_headers ${gen_dir}/${base}.h)
endforeach()

# -cs: members named like their type in another case (Header header).
# No -typeobject: Cyclone rejects endpoints that announce TypeInformation.
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -replace -cs -d ${gen_dir} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_paths} > ${gen_dir}/fastddsgen.log
  DEPENDS ${idl_paths}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "fastddsgen: generating message types from idl/*.idl"
  VERBATIM)

# The schema text of each topic type: Common.idl followed by the type's own
# file, preprocessor lines removed (MCAP omgidl readers do not preprocess).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/Common.idl common_idl)
string(REGEX REPLACE "(^|\n)#[^\n]*" "" common_idl "${common_idl}")
set(schema_entries "")
foreach(type ${VACGRASP_TOPIC_TYPES})
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${type}.idl type_idl)
  string(REGEX REPLACE "(^|\n)#[^\n]*" "" type_idl "${type_idl}")
  string(APPEND schema_entries "    {\"vg::${type}\", R\"vgidl(${common_idl}\n${type_idl})vgidl\"},\n")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_paths})
configure_file(schemas.cc.in ${gen_dir}/schemas.cc @ONLY)

add_library(vacgrasp_msgs SHARED ${gen_sources} messages.cc ${gen_dir}/schemas.cc)
add_library(vacgrasp::msgs ALIAS vacgrasp_msgs)
target_include_directories(vacgrasp_msgs SYSTEM PUBLIC
  $<BUILD_INTERFACE:${gen_dir}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/vacgrasp/generated>)
target_include_directories(vacgrasp_msgs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vacgrasp_msgs PUBLIC fastcdr)
set_target_properties(vacgrasp_msgs PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME msgs)

install(TARGETS vacgrasp_msgs EXPORT vacgrasp-targets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${gen_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vacgrasp/generated)
install(FILES ${VACGRASP_IDL_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/vacgrasp/idl)
install(FILES include/vacgrasp/messages.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vacgrasp)
