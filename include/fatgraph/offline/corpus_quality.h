// Quality of the motion a compiled asset plays, measured against the takes
// it was built from: the regression measures of `fatgraph bench quality`
// (issue 17; DESIGN.md "Quality, measured"), run the same way on every
// corpus so that a change tuned on one clip shows what it does to the rest.
//
// Definitions (every figure of docs/quality.md uses these):
// - Fat edge shape: members and the longest member's duration over the
//   shortest's (seconds = (frames - 1) / fps at the asset's rate).
// - Segment timing: a played segment (an edge from its start to the next
//   edge's start; the last, cut off by the end, is not counted) lies within
//   its members' bounds when its duration is in [0.9 × shortest, 1.1 ×
//   longest] of the members it played with non-zero weight at its start.
// - Root speed: mean horizontal speed of the root (m/s) over all frames;
//   the takes' mean is frame-weighted over the takes, the fastest take is the
//   take with the highest mean.
// - Rotation step: the largest change of any joint's local rotation from one
//   frame to the next (radians; the root's world rotation included), at the
//   asset's rate. The takes' p99.9 and maximum are over all their frames.
// - Angular acceleration at hubs: the largest of any joint within 2 frames of
//   a hub transition (rad/s²), against the takes' p99 over all frames.
// - Foot skating: motion_quality.h's (mean horizontal foot speed in
//   contact, body heights per second); the takes' value is their
//   contact-weighted mean. The synthesis is measured with the character
//   options given (foot locking on by default) over every seed, and once
//   more with foot locking switched the other way on the first seed.
// - Knee step: motion_quality.h's knee_angle_steps; the synthesis' largest
//   against the takes' p99.9 and largest over all their frames.
// - Target following: a circle of world targets (radius `circle_radius`,
//   through the start point, turning left, one target per step at the
//   median step length of the locomotion edge apart) aims each played edge
//   of a locomotion space (the root at the edge's last frame). The played
//   motion is written as BVH and read back; the root's floor position at
//   each aimed edge's end (interpolated between the file's frames) is
//   compared with the target and with the run time's prediction
//   (TargetReport::expected). Distances are horizontal, over the height.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/character.h"

namespace fg {

struct CorpusQualityOptions {
  double seconds = 60.0;         // synthesized per seed. [Units] s. [Limit] (0, 86400].
  int seeds = 3;                 // runs of random weights at hubs. [Limit] 1..1000.
  std::uint64_t first_seed = 1;  // seeds first_seed, first_seed + 1, ...
  double circle_radius = 4.0;    // of the targets. [Units] metres. [Limit] (0, 1e4).
  rt::CharacterOptions character;
};

struct FatEdgeShape {
  int members = 0;
  double shortest_s = 0.0, longest_s = 0.0;
  double length_ratio() const { return shortest_s > 0.0 ? longest_s / shortest_s : 0.0; }
};

// The takes' distributions (the sources, at the asset's rate, on its
// skeleton).
struct TakeRanges {
  int takes = 0;
  double seconds = 0.0;
  double height = 0.0;                    // metres: the asset's
  double root_speed_mean = 0.0;           // m/s, frame-weighted
  double root_speed_fastest = 0.0;        // m/s, the fastest take's mean
  double rotation_step_p999 = 0.0;        // rad per frame
  double rotation_step_max = 0.0;         // rad per frame
  double angular_acceleration_p99 = 0.0;  // rad/s²
  double foot_skating = 0.0;              // body heights per second
  double knee_step_p999 = 0.0;            // rad per frame
  double knee_step_max = 0.0;             // rad per frame
  // Root speed smoothed over half a second, pooled over every take's frames:
  // the 5th and 95th percentiles (the picture's band).
  double speed_p05 = 0.0, speed_p95 = 0.0;
};

// The synthesized runs, pooled over the seeds.
struct SynthesisRanges {
  double seconds = 0.0;
  int segments = 0;                       // counted (complete) played segments
  int within_bounds = 0;                  // of them, within their members' bounds
  double shortest_ratio = 0.0;            // min over segments of duration / shortest member
  double longest_ratio = 0.0;             // max over segments of duration / longest member
  double root_speed_mean = 0.0;           // m/s
  double rotation_step_max = 0.0;         // rad per frame
  double hub_angular_acceleration = 0.0;  // rad/s², the largest near a hub
  double foot_skating = 0.0;              // body heights per second
  // The first seed again with foot locking the other way round (off when
  // the options have it on).
  double foot_skating_other = 0.0;
  double knee_step_max = 0.0;  // rad per frame
  double knee_step_max_other = 0.0;
  std::vector<double> speed_curve;  // the first seed's smoothed root speed per frame
  double fps = 30.0;
};

struct TargetFollowing {
  bool measured = false;
  std::string why_not;  // when not measured
  int targets = 0;      // aimed edges measured
  double step_m = 0.0;  // the median step the targets are apart
  // The heading change a step of the circle asks (step / radius) and the
  // largest turn that way (left, or right for the right-hand circle) of one
  // member of the locomotion edge (degrees): a corpus whose members turn
  // less than the circle asks cannot follow it.
  double turn_needed_deg = 0.0, turn_most_deg = 0.0;
  // Horizontal distances over the height: BVH root at the edge's end
  // against the target, and against the run time's prediction.
  double target_mean = 0.0, target_p95 = 0.0;
  double prediction_mean = 0.0, prediction_p95 = 0.0;
};

struct CorpusQuality {
  std::vector<FatEdgeShape> fat_edges;  // the asset's, in its order
  TakeRanges takes;
  SynthesisRanges synthesis;
  TargetFollowing targets;        // the circle turning left
  TargetFollowing targets_right;  // its mirror image, turning right
};

// Measures `asset` against `takes` (the project's clips as compiled: on the
// asset's skeleton, at its rate). `progress` (may be empty) gets 0..1.
// Errors: no takes, options out of range, a take at another rate, a failed
// synthesis, the BVH round trip failing (with `scratch_dir` for the file,
// which must exist).
[[nodiscard]] Result<CorpusQuality> measure_corpus_quality(
    const rt::Asset& asset, const std::vector<Motion>& takes, const CorpusQualityOptions& options,
    const std::string& scratch_dir, const std::function<void(double)>& progress = {});

// The root speed over time of the first seed's run against the takes' band
// (5th to 95th percentile), their mean and the fastest take's mean: PNG or
// SVG by the extension, written atomically.
Status write_root_speed_picture(const std::string& path, const CorpusQuality& quality,
                                const std::string& title);

}  // namespace fg
