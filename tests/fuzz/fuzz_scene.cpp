// libFuzzer entry for the scene reader (FBX, glTF, Collada through Assimp):
// the first byte picks the format, the rest is the file. Any bytes must give
// a Motion that validates or an Error with a message — never a crash, hang,
// or huge allocation in our code. (Assimp itself is not instrumented: this
// finds what our reading of its scene does with what it lets through.)
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fatgraph/io/scene_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const names[] = {"fuzz.fbx", "fuzz.glb", "fuzz.gltf", "fuzz.dae"};
  const std::string name = names[data[0] % 4];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  fg::SceneReadOptions options;
  options.fps_if_unknown = 30.0;
  auto motion = fg::parse_scene_motion(bytes, name, options);
  if (motion) {
    const fg::Status valid = fg::validate_motion(motion->motion);
    if (!valid) {
      std::fprintf(stderr, "accepted an invalid motion: %s\n", valid.error().message.c_str());
      std::abort();
    }
  }
  if (!motion && motion.error().message.empty()) std::abort();
  return 0;
}
