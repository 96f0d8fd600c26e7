# The `vacgrasp` executable. Verbs that live with their libraries (solve, plan,
# bag, record, play) are added when those targets exist, so this folder never
# needs to know more than their function names.
set(extra_verbs "")
set(extra_decls "")
set(extra_libs "")
macro(vacgrasp_verb target verb summary function header)
  if(TARGET ${target})
    string(APPEND extra_decls "#include <${header}>\n")
    string(APPEND extra_verbs "{\"${verb}\", \"${summary}\", ${function}}, ")
    list(APPEND extra_libs ${target})
  endif()
endmacro()
vacgrasp_verb(vacgrasp_grasp solve "solve one grasp problem file (MODEL.md section 5)"
  vacgrasp::grasp::run_solve_command vacgrasp/grasp/solve_command.hpp)
vacgrasp_verb(vacgrasp_perception_plan plan "perceive (and plan) one cloud file, print JSON"
  vacgrasp::perception::run_plan_command vacgrasp/perception/plan_command.hpp)
vacgrasp_verb(vacgrasp_mcap bag "inspect, recover and compare MCAP recordings"
  vacgrasp::mcap::run_bag_command vacgrasp/mcap/bag_command.hpp)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/extra_verbs.hpp.new
  "#pragma once\n${extra_decls}#define VACGRASP_EXTRA_VERBS ${extra_verbs}\n")
file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/extra_verbs.hpp.new ${CMAKE_CURRENT_BINARY_DIR}/extra_verbs.hpp ONLY_IF_DIFFERENT)

add_executable(vacgrasp main.cc run_command.cc graph_command.cc topic_command.cc record_play_command.cc)
target_include_directories(vacgrasp PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(vacgrasp PRIVATE vacgrasp_runtime ${extra_libs})
target_compile_options(vacgrasp PRIVATE ${VACGRASP_WARNINGS})
install(TARGETS vacgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
