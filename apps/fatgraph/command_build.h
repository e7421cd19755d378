// `fatgraph build` and what `report` and `edit` share with it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cli_common.h"
#include "fatgraph/offline/build.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"
#include "progress_bar.h"

namespace fg::cli {

Command add_build_command(CLI::App& root);

// What `fatgraph build` takes (its options as typed), apart from the output.
struct BuildArgs {
  std::vector<std::string> files;
  ImportArgs import;
  std::optional<int> window;  // frames; unset: a third of a second
  // The graph builder's settings as BuildRequest takes them (thresholds
  // unset: the profile's), and the distance scan's threads.
  std::optional<double> pose_threshold, edge_threshold;
  int hubs = 0;
  std::optional<int> min_matches;
  double min_gap_s = kDefaultMinGapSeconds;
  WorkerPool* pool = nullptr;
  std::vector<std::string> bases;       // CLIP:FRAME texts (--base)
  std::string profile = "general";      // build_profile.h
  std::string skeleton;                 // character skeleton file; empty = the first clip's
  std::string joint_map;                // joint map file; may be empty
  std::vector<std::string> rest_poses;  // "FILE:FRAME" rest poses for retargeting
  bool mirror = false;                  // add every file's mirror image (--mirror)
  bool mirror_hubs = false;             // every hub with its mirror image (--mirror-hubs)
  std::string match_contacts;           // "on", "off" or empty: the profile's (--match-contacts)
};

// build_project() (offline/build.h) on the parsed arguments, its stages
// shown through `reporter`. The benchmarks and `fatgraph demo` run exactly
// this.
Result<BuiltProject> run_build(const BuildArgs& args, StageReporter& reporter);

// The JSON summary of a graph (frames, hubs with base and match_count,
// edges, fat edges with from, to, members).
nlohmann::json graph_summary(const PoseFeatures& features, const FatGraph& graph);
// The summary's strongly connected parts as lines of text.
std::string connected_parts_text(const nlohmann::json& summary);

Command add_report_command(CLI::App& root);

// The report's pictures (DIR ends in '/'): timeline.png, the clips with their
// hub frames and segments coloured by fat edge (the paper's Figure 1), and
// distance.png, the pose distance heat map (computed on `pool`; nullptr =
// WorkerPool::shared()).
Status write_report_pictures(const Project& project, const PoseFeatures& features,
                             const std::string& dir, int width = 1600, bool quiet = false,
                             WorkerPool* pool = nullptr);

// `fatgraph demo` (command_demo.cpp).
Command add_demo_command(CLI::App& root);

}  // namespace fg::cli
