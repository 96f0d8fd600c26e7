# The tree builds with folders excluded (docs/architecture.md "Building part of
# the tree"): the runtime-only variant, which needs no PCL, OpenCV or Ipopt and
# has no mcap, builds, and its CLI leaves out exactly the verbs of what is missing.
add_test(NAME Build.RuntimeOnlyVariantBuildsWithoutAlgorithmLibraries
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_variant_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/test_tmp/variant_runtime_only
          "cloud_io;perception;grasp;grasp_planner;synthetic;mcap;file_sensor;grasp_solver;synthetic_sensor;recorder;player"
          "run;graph;topic;plugins"
          "plan;solve;bag;record;play")
set_tests_properties(Build.RuntimeOnlyVariantBuildsWithoutAlgorithmLibraries PROPERTIES TIMEOUT 1200)

# The dependency rules of docs/architecture.md, checked on the sources.
add_test(NAME Build.LayoutFollowsTheDependencyRules
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.sh ${PROJECT_SOURCE_DIR})
