// save_fbx() in a build configured without Assimp: every file is refused,
// saying why.
#include "fatgraph/io/fbx_writer.h"

namespace fg {

bool fbx_writing_supported() { return false; }

Status save_fbx(const std::string& path, const Motion&) {
  return Error{path, 0,
               "this build of fatgraph was configured without Assimp, which writes FBX "
               "(scripts/setup installs libassimp-dev)",
               ErrorCode::kUnsupported};
}

}  // namespace fg
