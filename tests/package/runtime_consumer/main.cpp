// What an engine does with an installed fatgraph run time and nothing else:
// loads a .fg asset, lets a character walk on it for 3 s, and checks that it
// walked. `fatgraph_runtime_consumer ASSET.fg`; exits 0 when every check
// holds.
#include <cmath>
#include <cstdio>

#include "fatgraph/core/version.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/character.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fatgraph_runtime_consumer ASSET.fg\n");
    return 2;
  }
  auto asset = fg::rt::load_asset(argv[1]);
  if (!asset.ok()) {
    std::fprintf(stderr, "FAILED: %s\n", asset.error().to_string().c_str());
    return 1;
  }
  auto character = fg::rt::Character::create(*asset);
  if (!character.ok()) {
    std::fprintf(stderr, "FAILED: %s\n", character.error().to_string().c_str());
    return 1;
  }
  for (int f = 0; f < 90; ++f) character->update(1.0f / 30.0f);
  const fg::Vec3 root = character->root().translation;
  const double walked = std::hypot(static_cast<double>(root.x), static_cast<double>(root.z));
  std::printf("fatgraph %s run time: %zu joints, walked %.2f m\n", FG_VERSION_STRING,
              character->local_rotations().size(), walked);
  return walked > 1.5 ? 0 : 1;
}
