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

// Saves the project of a fresh build: the clips with their import settings
// and root scales (`mapping`, one per clip), the character skeleton and
// joint map of `character`, the metric and thresholds used, and the graph.
Status save_built_project(const std::string& path, const std::vector<std::string>& files,
                          const ImportArgs& import, const PoseFeatures& features,
                          const GraphBuildOptions& options, const FatGraph& graph,
                          const Project& character, const std::vector<MappingReport>& mapping);

Command add_report_command(CLI::App& root);

}  // namespace fg::cli
