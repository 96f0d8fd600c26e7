# vacgrasp_recording: what the recorder and player components do, without DDS:
# topic selection, lossless writing of the exact CDR bytes, loss counting,
# splitting, snapshot mode with triggers given by the caller; playback timing,
# remapping, lockstep. Over libs/mcap (files) and libs/cdr (schemas). No
# message type is known here: the recorder component says what triggers a snapshot.
vacgrasp_requires(vacgrasp_mcap vacgrasp_cdr)
add_library(vacgrasp_recording STATIC src/recorder.cc src/player.cc)
target_include_directories(vacgrasp_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vacgrasp_recording PUBLIC vacgrasp_mcap vacgrasp_cdr)
set_target_properties(vacgrasp_recording PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(vacgrasp_recording PRIVATE ${VACGRASP_WARNINGS})
