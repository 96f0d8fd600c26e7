# vacgrasp_cell: the pick cycle as a pure state machine (events in, actions out,
# time given by the caller). The cell_controller component is its glue.
add_library(vacgrasp_cell STATIC src/pick_cycle.cc)
target_include_directories(vacgrasp_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_cell PUBLIC vacgrasp_msgs)
target_compile_features(vacgrasp_cell PUBLIC cxx_std_17)
set_target_properties(vacgrasp_cell PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_cell PRIVATE ${VACGRASP_WARNINGS})
