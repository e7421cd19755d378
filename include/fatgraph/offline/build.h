// A fresh build from motion files (Shin & Oh section 3), as `fatgraph
// build`, `bench build`, `bench quality` and `demo` run it: load every file,
// map the clips onto one character skeleton, their pose features with the
// profile's metric, then hubs, edges and fat edges. Any tool that links
// fatgraph::offline builds exactly what the command line builds.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/io/character_mapping.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"

namespace fg {

// The stages a build reports through GraphBuildOptions::stage_progress
// before build_fat_graph's own (kStageMatchSearch and the rest).
inline constexpr std::string_view kStageLoad = "load";
inline constexpr std::string_view kStageFeatures = "features";

struct BuildRequest {
  std::vector<std::string> files;  // .bvh or .amc, at least one
  ImportOptions import;            // one setting for every file (io/import.h)
  std::optional<int> window;       // pose window in frames; unset: a third of a second
  // The graph builder's settings; GraphBuildOptions (graph_builder.h) gives
  // each one's units and limits. Thresholds left unset are the profile's
  // (build_profile.h).
  std::optional<double> pose_threshold;
  std::optional<double> edge_threshold;
  int hubs = 0;
  std::optional<int> min_matches;
  double min_gap_s = kDefaultMinGapSeconds;
  // Threads of the distance scan; nullptr = WorkerPool::shared().
  WorkerPool* pool = nullptr;
  // Per stage: the graph builder's, after kStageLoad (fraction of the files
  // read) and kStageFeatures. May be empty.
  StageProgress stage_progress;
  // Base frames you choose, "CLIP:FRAME" (frame_ref.h; clips numbered as
  // `files`, then their mirror images), each becoming a hub of its own.
  std::vector<std::string> bases;
  BuildProfile profile = BuildProfile::kGeneral;
  std::string skeleton;   // character skeleton file (.bvh, .asf); empty = the first clip's
  std::string joint_map;  // joint map file (io/joint_map.h); empty = names as they are
  // Rest poses for retargeting, "FILE:FRAME" each (Project::rest_poses).
  std::vector<std::string> rest_poses;
  // Adds the mirror image of every file (io/mirror.h) as a clip of its own,
  // named NAME~m, after the files: turns one way gain the other way's.
  bool mirror = false;
  // With `mirror`: every automatic hub comes with its mirror image
  // (GraphBuildOptions::mirror_clip), so that the graph is its own mirror
  // image; a walk's edges are then steps, not cycles (docs/graph.md,
  // "Mirrored hubs"). Without `mirror`, refused.
  bool mirror_hubs = false;
  // Hubs match only frames whose feet touch the floor as the base's do
  // (GraphBuildOptions::match_contacts); unset: the profile's (on, off for
  // kicks).
  std::optional<bool> match_contacts;
};

// Below this share of the motion in the largest strongly connected part
// (graph_parts.h), a build warns: the loop a character can play forever is a
// small piece of the corpus (docs/graph.md, "Short takes").
inline constexpr double kThinLoopShare = 0.2;

struct BuiltProject {
  // Ready for save_project(): the clips (absolute paths, with their import
  // settings and root scales), the character, the metric and thresholds
  // used, and the graph.
  Project project;
  std::vector<Motion> clips;           // mapped onto the character skeleton
  std::vector<MappingReport> mapping;  // per clip
  PoseFeatures features;
  GraphBuildOptions options;  // as used: the bases resolved, the profile's thresholds
  // What a user should know about the result, one sentence each (today:
  // a loop thinner than kThinLoopShare). The build still succeeded.
  std::vector<std::string> warnings;
};

// Errors: an empty file list; a file that cannot be read, mirrored or
// mapped (its own error); a base that names no frame or repeats one (field "base"); a
// legs-only profile on a skeleton without two named feet (field "profile");
// the graph builder's errors.
[[nodiscard]] Result<BuiltProject> build_project(const BuildRequest& request);

}  // namespace fg
