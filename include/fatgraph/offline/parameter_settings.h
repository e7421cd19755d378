// The parameterization choices a project keeps (its "parameterization"
// object; docs/project_file.md): per fat edge the joint of interest, the
// time instance and the sampling, so that `fatgraph compile` rebuilds the
// same parameter spaces every time. The grids themselves live only in the
// compiled asset.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

// Defaults and limits of a parameter space's sampling: the one place they
// are written (ParameterizeOptions, the project file's reader and `fatgraph
// param` use these).
inline constexpr int kDefaultParameterSamples = 300;
inline constexpr int kMinParameterSamples = 3;  // a triangle's worth
inline constexpr int kMaxParameterSamples = 100000;
inline constexpr int kDefaultParameterGrid = 32;  // rt::kMinGrid .. rt::kMaxGrid
// Extrapolation lets weights go down to -bound, bound in (0, kMaxExtrapolationBound].
inline constexpr double kDefaultExtrapolationBound = 0.3;
inline constexpr double kMaxExtrapolationBound = 1.0;

struct EdgeParameterSettings {
  int fat_edge = 0;  // index into the project's fat edges
  bool enabled = true;
  std::string joint;   // a joint's name; empty = automatic
  double time = -1.0;  // reference frame; < 0 = automatic
  int samples = kDefaultParameterSamples;
  int grid = kDefaultParameterGrid;
  std::uint64_t seed = 1;
  // Extrapolation beyond convex blends, weights down to -extrapolation_bound.
  bool extrapolate = false;
  double extrapolation_bound = kDefaultExtrapolationBound;

  friend bool operator==(const EdgeParameterSettings&, const EdgeParameterSettings&) = default;
};

struct ParameterSettings {
  // Every fat edge of two members or more that `edges` does not list gets a
  // parameter space with the automatic choices.
  bool automatic = true;
  std::vector<EdgeParameterSettings> edges;  // at most one per fat edge

  friend bool operator==(const ParameterSettings&, const ParameterSettings&) = default;
};

// Every entry names a fat edge of the project (`fat_edges`: how many it
// has) at most once, and its choices are in range. The error names the field
// as the project file spells it ("parameterization.edges[1].grid: expected
// ..."); the file's reader applies the same checks.
[[nodiscard]] Status validate_parameter_settings(const ParameterSettings& settings, int fat_edges);

// The entry for project fat edge k, or null.
const EdgeParameterSettings* find_edge_settings(const ParameterSettings& settings, int k);

}  // namespace fg
