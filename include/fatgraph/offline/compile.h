// The compiler: an authored project into the run time's immutable asset
// (DESIGN.md step 8; runtime/asset.h says what the asset holds).
//
// What it decides:
// - The character skeleton is the project's (project_character_skeleton:
//   its skeleton file, else clip 0's from its body root down); every clip
//   not on it yet is mapped onto it (io/character_mapping.h: joints by
//   name below the body root, local rotations as recorded, root translation
//   scaled by the ratio of leg lengths), so the run time plays one skeleton.
// - The graph is pruned to its largest strongly connected part (hubs joined
//   by fat edges, measured by the segments it holds), as motion graphs are
//   (Kovar, Gleicher & Pighin 2002), so a character can never reach a hub it
//   cannot leave. What is dropped is reported.
// - Each fat edge's reference is its longest member; time maps come from DTW
//   between the reference and each member on the project's pose metric, the
//   same correspondence the authoring step measured (Shin & Oh section 5.1).
// - The heading of the root is the floor projection of one root axis, the
//   one perpendicular to the root's mean up direction over the corpus (the
//   rest pose is not assumed upright, so no fixed axis is safe).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/offline/graph_parts.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/runtime/asset.h"

namespace fg {

inline constexpr double kDefaultHeadingSmoothing = 0.25;  // seconds
inline constexpr double kMaxHeadingSmoothing = 10.0;      // seconds

// The asset rates compile_project accepts (CompileOptions::fps).
inline constexpr double kMinAssetFps = 1.0;
inline constexpr double kMaxAssetFps = 1000.0;

struct CompileOptions {
  // Working rate of the asset; unset = the project's. Other rates resample
  // each segment and scale its time maps. [Units] frames per second.
  // [Limit] kMinAssetFps..kMaxAssetFps.
  std::optional<double> fps;
  // Build the parameter spaces the project's settings ask for
  // (parameter_settings.h; by default every fat edge of two members or more).
  bool parameterize = true;
  // Seconds (standard deviation of a centred Gaussian) over which each
  // clip's facing is smoothed before it becomes the heading of its frames;
  // 0 takes every frame's own facing. The pelvis swings from side to side
  // within a gait cycle, so a frame's own facing at a hub is off the
  // direction of travel by the swing's phase there, and every step of a
  // steered walk is aimed that far off (docs/runtime.md, "Heading").
  // [Units] seconds [Limits] 0 to kMaxHeadingSmoothing.
  double heading_smoothing = kDefaultHeadingSmoothing;
  // Fraction done in (0, 1]; may be empty.
  std::function<void(double)> progress;
};

struct CompileReport {
  // For every project hub / fat edge, its index in the asset or -1 (dropped).
  std::vector<int> hub_index;
  std::vector<int> fat_edge_index;
  int hubs_dropped = 0;
  int fat_edges_dropped = 0;
  int segments_dropped = 0;  // members of dropped fat edges
  int segments = 0;
  int frames = 0;
  // Root axis used for headings, in the root's own frame.
  Vec3 heading_axis{};
  // Per parameter space built: asset fat edge, joint, time, whether the
  // edge was found locomotion-like, and the out-of-plane residual / height.
  struct Space {
    int fat_edge = 0;
    int joint = 0;
    float time = 0.0f;
    bool locomotion = false;
    double residual = 0.0;
  };
  std::vector<Space> spaces;
};

// `clips` are the project's clips imported at its rate (import_project_clips)
// and `features` their pose features (build_project_features). Errors: no fat
// edge, a clip that cannot be mapped onto the character (another topology, a
// main-chain joint missing), a graph whose largest
// strongly connected part holds no fat edge, a bad rate, parameterization
// settings that name a joint the skeleton lacks or a time past the edge.
[[nodiscard]] Result<rt::Asset> compile_project(const Project& project,
                                                const std::vector<Motion>& clips,
                                                const PoseFeatures& features,
                                                const CompileOptions& options = {},
                                                CompileReport* report = nullptr);

// The whole way from a loaded project to its asset: imports its clips
// (progress as import_project_clips), builds their pose features and
// compiles. Errors without a file of their own name `file` (the project's).
[[nodiscard]] Result<rt::Asset> compile_loaded_project(
    const Project& project, const std::string& file, const CompileOptions& options = {},
    CompileReport* report = nullptr, const std::function<void(double)>& import_progress = {});

}  // namespace fg
