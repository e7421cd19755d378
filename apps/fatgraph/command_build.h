// `fatgraph build` and what `report` and `edit` share with it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cli_common.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"
#include "progress_bar.h"

namespace fg::cli {

Command add_build_command(CLI::App& root);

// The stages of a build that come before build_fat_graph's own
// (kStageMatchSearch and the rest, graph_builder.h).
inline constexpr std::string_view kStageLoad = "load";
inline constexpr std::string_view kStageFeatures = "features";

// What `fatgraph build` takes (its options), apart from the output.
struct BuildRequest {
  std::vector<std::string> files;
  ImportArgs import;
  int window = 0;                   // frames; 0 = a third of a second
  GraphBuildOptions graph;          // thresholds and counts (0 = defaults or the profile's)
  std::vector<std::string> bases;   // CLIP:FRAME texts (--base)
  std::string profile = "general";  // build_profile.h
  std::string skeleton;             // character skeleton file; empty = the first clip's
  std::string joint_map;            // joint map file; may be empty
};

struct BuildRun {
  std::vector<Motion> clips;           // mapped onto the character skeleton
  Project character;                   // the skeleton and joint map the clips were mapped with
  std::vector<MappingReport> mapping;  // per clip
  std::vector<double> joint_weights;   // the profile's pose-metric weights; empty = defaults
  PoseFeatures features;
  GraphBuildOptions options;  // as used: the bases resolved, the profile's thresholds
  FatGraph graph;
};

// What `fatgraph build` does before saving, stage by stage through
// `reporter`: load the files, map them onto one character skeleton, their
// pose features (with the profile's weights), the graph. The benchmark and
// `fatgraph demo` run exactly this.
Result<BuildRun> run_build(const BuildRequest& request, StageReporter& reporter);

// Saves the project of run_build (the clips with their import settings and
// root scales, the character, the metric and thresholds used, the graph).
Status save_build_run(const std::string& path, const BuildRequest& request, const BuildRun& run);

// The JSON summary of a graph (frames, hubs with base and match_count,
// edges, fat edges with from, to, members).
nlohmann::json graph_summary(const PoseFeatures& features, const FatGraph& graph);
// The summary's strongly connected parts as lines of text.
std::string connected_parts_text(const nlohmann::json& summary);

// Saves the project of a fresh build: the clips with their import settings
// and root scales (`mapping`, one per clip), the character skeleton and
// joint map of `character`, the metric and thresholds used, and the graph.
Status save_built_project(const std::string& path, const std::vector<std::string>& files,
                          const ImportArgs& import, const PoseFeatures& features,
                          const GraphBuildOptions& options, const FatGraph& graph,
                          const Project& character, const std::vector<MappingReport>& mapping,
                          const std::vector<double>& joint_weights = {});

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
