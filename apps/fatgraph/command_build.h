// `fatgraph build` and what `report` and `edit` share with it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cli_common.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "progress_bar.h"

namespace fg::cli {

Command add_build_command(CLI::App& root);

// The stages of a build that come before build_fat_graph's own
// (kStageMatchSearch and the rest, graph_builder.h).
inline constexpr std::string_view kStageLoad = "load";
inline constexpr std::string_view kStageFeatures = "features";

struct BuildRun {
  std::vector<Motion> clips;
  PoseFeatures features;
  GraphBuildOptions options;  // as used: the bases resolved
  FatGraph graph;
};

// What `fatgraph build` does before saving, stage by stage through
// `reporter`: load the files, their pose features, the graph. `bases` are
// CLIP:FRAME texts (--base). The benchmark runs exactly this.
Result<BuildRun> run_build(const std::vector<std::string>& files, const ImportArgs& import,
                           int window, const GraphBuildOptions& graph_options,
                           const std::vector<std::string>& bases, StageReporter& reporter);

// The JSON summary of a graph (frames, hubs with base and match_count,
// edges, fat edges with from, to, members).
nlohmann::json graph_summary(const PoseFeatures& features, const FatGraph& graph);

// Saves the project of a fresh build: the clips with their import settings,
// the metric and thresholds used, and the graph.
Status save_built_project(const std::string& path, const std::vector<std::string>& files,
                          const ImportArgs& import, const PoseFeatures& features,
                          const GraphBuildOptions& options, const FatGraph& graph);

Command add_report_command(CLI::App& root);

}  // namespace fg::cli
