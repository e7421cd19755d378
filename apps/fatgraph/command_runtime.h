// The commands that compile and play run-time assets: compile, synth,
// evaluate, bench runtime, param and evaluate-param.
#pragma once

#include "cli_common.h"
#include "fatgraph/runtime/asset.h"

namespace fg::cli {

Command add_compile_command(CLI::App& root);
Command add_synth_command(CLI::App& root);
Command add_evaluate_command(CLI::App& root);
Command add_bench_runtime_command(CLI::App& bench);
Command add_param_command(CLI::App& root);
Command add_evaluate_param_command(CLI::App& root);

// A parameter space's joint, time, residual, axes and extent.
nlohmann::json parameter_space_json(const rt::Asset& asset, const rt::ParameterSpace& space);

// Hubs and fat edges of an asset (names, hubs, member counts, lengths).
nlohmann::json asset_summary(const rt::Asset& asset);

}  // namespace fg::cli
