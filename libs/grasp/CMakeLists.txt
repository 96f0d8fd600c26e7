# vacgrasp_grasp: the grasp mechanics of MODEL.md sections 3-5, no middleware.
# Clp and Ipopt stay behind this library's own headers (only .cc files include them).
add_library(vacgrasp_grasp STATIC
  src/problem.cc
  src/geometry.cc
  src/lp_model.cc
  src/fixed_pose.cc
  src/structure.cc
  src/solver_common.cc
  src/solver_lp.cc
  src/solver_ipopt.cc
  src/problem_file.cc
  src/seal_check.cc
)
target_include_directories(vacgrasp_grasp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_library(VACGRASP_GLPK_LIBRARY glpk REQUIRED)
find_path(VACGRASP_GLPK_INCLUDE glpk.h REQUIRED)
target_include_directories(vacgrasp_grasp SYSTEM PRIVATE ${VACGRASP_GLPK_INCLUDE})
target_link_libraries(vacgrasp_grasp PRIVATE PkgConfig::CLP PkgConfig::IPOPT ${VACGRASP_GLPK_LIBRARY} yaml-cpp vacgrasp_params nlohmann_json::nlohmann_json)

target_compile_options(vacgrasp_grasp PRIVATE ${VACGRASP_WARNINGS})
