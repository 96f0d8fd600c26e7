# Helpers of the top-level CMakeLists.txt: which folders are built, and the
# third-party packages only the built folders need.

# VACGRASP_EXCLUDE: folder names to leave out of libs/, components/, tests/ and
# bench/ (e.g. -DVACGRASP_EXCLUDE="perception;mcap"). What needs an excluded
# library is left out with it, saying so (vacgrasp_requires).
set(VACGRASP_EXCLUDE "" CACHE STRING "folder names of libs/components/tests/bench to leave out")

# vacgrasp_wanted(OUT name...): OUT is TRUE when at least one of the named
# folders is built, so a package only they need is looked up (and required).
function(vacgrasp_wanted out)
  set(${out} FALSE PARENT_SCOPE)
  foreach(name ${ARGN})
    if(NOT name IN_LIST VACGRASP_EXCLUDE)
      set(${out} TRUE PARENT_SCOPE)
    endif()
  endforeach()
endfunction()

# vacgrasp_add_dirs(PARENT name...): adds PARENT/name for each name, in the
# order given (dependencies first), unless excluded.
function(vacgrasp_add_dirs parent)
  foreach(child ${ARGN})
    if(NOT child IN_LIST VACGRASP_EXCLUDE)
      add_subdirectory(${parent}/${child})
    endif()
  endforeach()
endfunction()

# vacgrasp_add_subdirs(DIR): every sub-folder of DIR with a CMakeLists.txt, in
# name order, unless excluded: for folders whose members do not depend on each
# other (components/, bench/, a tests/ sub-tree), so adding one needs no edit.
function(vacgrasp_add_subdirs dir)
  file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt AND NOT child IN_LIST VACGRASP_EXCLUDE)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

# vacgrasp_requires(target...): in a folder's CMakeLists.txt, before anything
# else: when one of our targets it needs was excluded, the folder is left out
# with a STATUS line instead of failing at link time. A macro so that return()
# leaves the calling CMakeLists.txt.
macro(vacgrasp_requires)
  set(_vg_missing "")
  foreach(_vg_target ${ARGN})
    if(NOT TARGET ${_vg_target})
      list(APPEND _vg_missing ${_vg_target})
    endif()
  endforeach()
  if(_vg_missing)
    file(RELATIVE_PATH _vg_here ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
    message(STATUS "${_vg_here}: left out (needs ${_vg_missing}, excluded by VACGRASP_EXCLUDE)")
    return()
  endif()
endmacro()
