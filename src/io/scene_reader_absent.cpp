// The scene reader of a build configured without Assimp: every scene file
// is refused, saying why and what to install, rather than read as unknown.
#include "fatgraph/io/scene_reader.h"

namespace fg {

namespace {

Error without_assimp(const std::string& path) {
  return Error{path, 0,
               "this build of fatgraph reads no FBX, glTF or Collada file: it was configured "
               "without Assimp (install libassimp-dev, as scripts/setup does, and configure "
               "again)",
               ErrorCode::kUnsupported};
}

}  // namespace

bool scene_files_supported() { return false; }

Result<std::vector<std::string>> list_scene_takes(const std::string& path) {
  return without_assimp(path);
}

Result<SceneMotion> read_scene_motion(const std::string& path, const SceneReadOptions&) {
  return without_assimp(path);
}

Result<SceneMotion> parse_scene_motion(std::string_view, const std::string& name,
                                       const SceneReadOptions&) {
  return without_assimp(name);
}

}  // namespace fg
