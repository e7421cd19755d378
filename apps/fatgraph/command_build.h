// `fatgraph build` and what `report` and `edit` share with it.
#pragma once

#include <string>
#include <vector>

#include "cli_common.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"

namespace fg::cli {

Command add_build_command(CLI::App& root);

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
// distance.png, the pose distance heat map.
Status write_report_pictures(const Project& project, const PoseFeatures& features,
                             const std::string& dir, int width = 1600, bool quiet = false);

// `fatgraph demo` (command_demo.cpp).
Command add_demo_command(CLI::App& root);

}  // namespace fg::cli
