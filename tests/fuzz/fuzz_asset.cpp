// libFuzzer entry for the .fg loader (issue 20). Two families of input:
// raw bytes (first byte 0), and "crafted assets": a small valid asset with
// the input's (offset, byte) pairs written into its payload and the header's
// FNV-1a checksum recomputed, so that damage gets past the checksum to the
// structural and value checks, as the hostile-input probe did. Whatever
// loads must play to finite motion (the asset contract of validate_asset).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/character.h"

namespace {

constexpr std::size_t kHeaderBytes = 32;  // asset_file.cpp: tag, version, 0, length, hash
constexpr std::size_t kHashAt = 24;

// Two synthetic walks compiled once: a small asset with a parameter space.
const std::vector<std::uint8_t>& base_asset() {
  static const std::vector<std::uint8_t> bytes = [] {
    std::vector<fg::Motion> clips;
    fg::Project project;
    for (int seed = 1; seed <= 2; ++seed) {
      fg::SyntheticWalkOptions o;
      o.steps = 8;
      o.seed = static_cast<std::uint64_t>(seed);
      auto walk = fg::generate_synthetic_walk(o);
      if (!walk) std::abort();
      clips.push_back(walk->motion);
      fg::ProjectClip pc;
      pc.path = "walk_" + std::to_string(seed) + ".bvh";
      pc.frames = walk->motion.frame_count;
      project.clips.push_back(pc);
    }
    std::vector<const fg::Motion*> pointers;
    for (const fg::Motion& m : clips) pointers.push_back(&m);
    auto features = fg::PoseFeatures::build(pointers);
    if (!features) std::abort();
    auto graph = fg::build_fat_graph(*features, {});
    if (!graph) std::abort();
    project.fps = clips[0].fps();
    project.graph = *graph;
    auto asset = fg::compile_project(project, clips, *features, {});
    if (!asset) std::abort();
    return fg::rt::serialize_asset(asset->data());
  }();
  return bytes;
}

std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

bool finite(const fg::Transform& t) {
  return std::isfinite(t.translation.x) && std::isfinite(t.translation.y) &&
         std::isfinite(t.translation.z) && std::isfinite(t.rotation.w) &&
         std::isfinite(t.rotation.x) && std::isfinite(t.rotation.y) && std::isfinite(t.rotation.z);
}

}  // namespace

// The base asset is compiled before the first input: under the fuzzer's
// instrumentation that takes longer than the per-input timeout.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)base_asset();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes;
  if (size > 0 && data[0] == 0) {
    bytes.assign(data + 1, data + size);
  } else {
    bytes = base_asset();
    const std::size_t payload = bytes.size() - kHeaderBytes;
    for (std::size_t i = 0; i + 5 <= size; i += 5) {
      std::uint32_t at = 0;
      std::memcpy(&at, data + i, 4);
      bytes[kHeaderBytes + at % payload] = data[i + 4];
    }
    const std::uint64_t hash = fnv1a(bytes.data() + kHeaderBytes, payload);
    std::memcpy(bytes.data() + kHashAt, &hash, sizeof hash);
  }
  auto asset = fg::rt::deserialize_asset(bytes, "fuzz.fg");
  if (!asset) return 0;
  auto character = fg::rt::Character::create(*asset, {});
  if (!character) return 0;
  // Three seconds at 30 fps: every joint of every frame finite.
  for (int f = 0; f < 90; ++f) {
    character->update(1.0f / 30.0f);
    for (const fg::Transform& t : character->forward_kinematics())
      if (!finite(t)) std::abort();
  }
  return 0;
}
