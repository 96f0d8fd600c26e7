# cmake -DOUT=schemas.cc -DDIR=foxglove_schemas -P embed_schemas.cmake: the
# JSON schemas of @foxglove/schemas as string constants.
set(body "// Generated from libs/hmi/foxglove_schemas by embed_schemas.cmake. Do not edit.\n#include <vacgrasp/hmi/foxglove_derived.hpp>\nnamespace vacgrasp {\nnamespace foxglove {\n")
foreach(pair "point_cloud_schema:foxglove.PointCloud" "scene_update_schema:foxglove.SceneUpdate" "frame_transforms_schema:foxglove.FrameTransforms")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 fn)
  list(GET pair 1 file)
  file(READ ${DIR}/${file}.json text)
  string(STRIP "${text}" text)
  string(APPEND body "const std::string& ${fn}() {\n  static const std::string s = R\"vgschema(${text})vgschema\";\n  return s;\n}\n")
endforeach()
string(APPEND body "}  // namespace foxglove\n}  // namespace vacgrasp\n")
file(WRITE ${OUT}.tmp "${body}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
