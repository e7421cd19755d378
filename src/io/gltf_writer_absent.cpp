// The glTF writer of a build configured without tinygltf: every glTF file
// is refused, saying why and what to install, and nothing is written.
#include "fatgraph/io/gltf_writer.h"

namespace fg {

bool gltf_writing_supported() { return false; }

Status save_gltf(const std::string& path, const Motion&, const GltfWriteOptions&) {
  return Error{path, 0,
               "this build of fatgraph writes no glTF file: it was configured without tinygltf "
               "(install libtinygltf-dev and nlohmann-json3-dev, as scripts/setup does, and "
               "configure again)",
               ErrorCode::kUnsupported};
}

}  // namespace fg
