// Playing a compiled asset offline: a timed script of events drives one
// character, and every frame is recorded as a clip (what `fatgraph synth`
// writes as BVH, and what the tests measure).
//
// Script format (text, one event per line, `#` starts a comment, times in
// seconds from the start, events applied in time order before the frame at
// or after their time):
//   at T action NAME|INDEX    queue a fat edge; it starts at the next hub it leaves
//   at T default NAME|INDEX   make a fat edge its hub's default continuation
//                             (what plays there when nothing is queued)
//   at T weights W0 W1 ...    weights over the members of the fat edge playing at T
//   at T random-weights       a new random convex mix for the fat edge playing at T
//   at T control U V          2D control in [-1, 1]^2 from T on (Character::set_control)
//   at T target X Y Z         a world point (metres) for an edge's joint of interest:
//                             targets queue up and each aims one edge, in order
//                             (the first edge itself when given at 0)
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/character.h"

namespace fg {

struct ScriptEvent {
  enum class Kind { kAction, kDefault, kWeights, kRandomWeights, kControl, kTarget };
  double time = 0.0;
  Kind kind = Kind::kAction;
  std::string action;          // kAction, kDefault: a fat edge's name or index
  std::vector<float> weights;  // kWeights; kControl: u, v; kTarget: x, y, z
  int line = 0;                // in the script, for messages
};

// Parses a script; errors name `file` and the line. Events come back sorted
// by time (stable: equal times keep their order).
[[nodiscard]] Result<std::vector<ScriptEvent>> parse_script(std::string_view text,
                                                            const std::string& file);

struct SynthesisOptions {
  // Length of the result. [Units] seconds. [Limit] (0, 86400].
  double seconds = 10.0;
  std::uint64_t seed = 1;  // random weights
  // Without any event in the script: a new random mix for every fat edge at
  // every hub (the next edge starts with fresh weights).
  bool random_weights_at_hubs = true;
  // Each scripted target is aimed knowing the one after it, when that one
  // has arrived (Character::set_target with `then_point`): a path of
  // targets is followed without the heading drifting off. False aims each
  // target alone.
  bool look_ahead = true;
  rt::CharacterOptions character;
};

// One played segment.
struct PlayedEdge {
  double start = 0.0;  // seconds
  int fat_edge = 0;
  int nonzero_weights = 0;
  // The edge's parameter space's joint (-1: none), the target it was aimed
  // at (when one was), and where the run time expects the joint to get
  // for that target (world, metres).
  int joint = -1;
  bool has_target = false, has_expected = false;
  Vec3 target{}, expected{};
  float time = 0.0f;  // the space's time instance, reference frames
  // Durations (seconds, (frames - 1) / fps) of the shortest and longest
  // member it played with non-zero weight at its start.
  double shortest_member_s = 0.0, longest_member_s = 0.0;
};

struct Synthesis {
  Motion motion;  // the asset's skeleton, at its rate, metres
  // Per frame, the character's heading (Character::heading(): radians about
  // +Y, facing (sin h, 0, cos h)), for a root bone (io/root_bone.h).
  std::vector<float> headings;
  std::vector<PlayedEdge> edges;
  int nan_frames = 0;
};

// Plays the script. Errors: an action naming no fat edge, weights whose count
// does not match the fat edge playing at their time (both with the script
// line), seconds outside (0, 24 h].
[[nodiscard]] Result<Synthesis> synthesize(const rt::Asset& asset,
                                           const std::vector<ScriptEvent>& script,
                                           const SynthesisOptions& options,
                                           const std::string& script_file = "script");

// A random convex mix over `members` (1 to 4 of them non-zero, at random),
// seeded by `state` (advanced).
std::vector<float> random_convex_weights(int members, std::uint64_t& state);

}  // namespace fg
