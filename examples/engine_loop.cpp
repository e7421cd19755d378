// An engine's frame loop around one fatgraph character, with nothing but
// fatgraph::runtime: load the asset, steer with a stick, move the engine's
// own transform by the character's root motion, and read the events.
//
//   engine_loop ASSET.fg [--seconds S]
//
// Prints one JSON object per event, then a summary line comparing the
// engine's transform with the character's own placement. Exit 1 on a bad
// asset, 2 on a bad command line.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/character.h"

namespace {

const char* event_name(fg::rt::EventType type) {
  switch (type) {
    case fg::rt::EventType::kHubReached:
      return "hub_reached";
    case fg::rt::EventType::kActionStarted:
      return "action_started";
    case fg::rt::EventType::kEdgeStarted:
      return "edge_started";
    case fg::rt::EventType::kTargetResolved:
      return "target_resolved";
    case fg::rt::EventType::kControlClamped:
      return "control_clamped";
  }
  return "unknown";
}

// The engine's side: a transform on the floor that it owns and moves.
struct EngineTransform {
  double x = 0.0, z = 0.0, heading = 0.0;
  void apply(const fg::rt::RootMotion& m) {
    // The displacement is in the character's frame at the frame's start.
    const double c = std::cos(heading), s = std::sin(heading);
    x += c * m.translation.x + s * m.translation.z;
    z += -s * m.translation.x + c * m.translation.z;
    heading += m.yaw;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* asset_path = nullptr;
  double seconds = 10.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      char* end = nullptr;
      seconds = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(seconds > 0.0 && seconds <= 3600.0)) {
        std::fprintf(stderr, "engine_loop: --seconds takes a number in (0, 3600], not '%s'\n",
                     argv[i]);
        return 2;
      }
    } else if (argv[i][0] != '-' && !asset_path) {
      asset_path = argv[i];
    } else {
      std::fprintf(stderr, "usage: engine_loop ASSET.fg [--seconds S]\n");
      return 2;
    }
  }
  if (!asset_path) {
    std::fprintf(stderr, "usage: engine_loop ASSET.fg [--seconds S]\n");
    return 2;
  }

  auto asset = fg::rt::load_asset(asset_path);
  if (!asset) {
    std::fprintf(stderr, "engine_loop: %s\n", asset.error().to_string().c_str());
    return 1;
  }
  auto character = fg::rt::Character::create(*asset);
  if (!character) {
    std::fprintf(stderr, "engine_loop: %s\n", character.error().to_string().c_str());
    return 1;
  }

  EngineTransform engine;  // starts where the character does (the origin)
  const float dt = 1.0f / 60.0f;
  const int frames = static_cast<int>(std::lround(seconds / dt));
  int events = 0;
  for (int f = 0; f < frames; ++f) {
    // The scripted stick: a slow sweep left and right, pushed past the edge
    // of the pad for a while (the character reports the clamp).
    const float t = static_cast<float>(f) * dt;
    if (!character->set_control(1.3f * std::sin(0.4f * t), 0.0f)) return 1;
    character->update(dt);
    engine.apply(character->root_motion());
    for (const fg::rt::Event& e : character->events()) {
      ++events;
      std::printf(
          "{\"frame\": %d, \"time\": %.5f, \"event\": \"%s\", \"fat_edge\": %d, \"hub\": %d, "
          "\"edge_serial\": %llu",
          f, static_cast<double>(t + e.time), event_name(e.type), e.fat_edge, e.hub,
          static_cast<unsigned long long>(e.edge_serial));
      if (e.type == fg::rt::EventType::kEdgeStarted)
        std::printf(", \"members\": %d, \"heaviest_weight\": %.4f", e.member_count,
                    static_cast<double>(e.weights[0]));
      if (e.type == fg::rt::EventType::kTargetResolved ||
          e.type == fg::rt::EventType::kControlClamped)
        std::printf(", \"u\": %.4f, \"v\": %.4f, \"outside\": %.4f", static_cast<double>(e.u),
                    static_cast<double>(e.v), static_cast<double>(e.outside));
      std::printf("}\n");
    }
  }
  const fg::Vec3 root = character->root().translation;
  const double off =
      std::hypot(engine.x - static_cast<double>(root.x), engine.z - static_cast<double>(root.z));
  std::printf(
      "{\"summary\": true, \"seconds\": %.3f, \"frames\": %d, \"events\": %d, \"walked\": %.4f, "
      "\"engine_off_character\": %.3g}\n",
      seconds, frames, events, std::hypot(engine.x, engine.z), off);
  return 0;
}
