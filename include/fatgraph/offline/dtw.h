// Dynamic time warping between two motion segments with the pose distance D
// of distance_matrix.h, and the segment distance of Shin & Oh's Eq. (1).
//
// Local cost c(i, j) = D(i, j)² between frame i of segment A (n frames) and
// frame j of segment B (m frames). The path runs monotonically from (0, 0) to
// (n − 1, m − 1) in steps (1, 0), (0, 1), (1, 1) and minimises
//   Σ over its steps of ω · c,   ω = 1 for (1, 0) and (0, 1), 2 for (1, 1)
// (and 2 for the start cell): every frame of A and every frame of B is
// counted exactly once, so the total weight is n + m for every path. The
// segment distance is that minimum over n + m:
//   distance = (Σ_t D(A(t), B(F(t)))² + Σ_s D(A(G(s)), B(s))²) / (n + m),
// Eq. (1) averaged over both directions (A to B and B to A). It is symmetric
// (swapping A and B gives the same number), 0 for identical segments, and
// equals Eq. (1) exactly when the path is the diagonal of equal lengths.
// Units: D is dimensionless (metres over height), so the distance is D².
#pragma once

#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/pose_features.h"

namespace fg {

// A strictly increasing piecewise-linear map from frame times of A (in
// frames, [0, n − 1]) to frame times of B ([0, m − 1]), with F(0) = 0 and
// F(n − 1) = m − 1. Its knots are the centres of the path's runs of equal
// steps, so F follows the path and its derivative is positive and piecewise
// constant (dT/dF of the paper's Eq. (2) is 1 / derivative). A segment of a
// single frame leaves nothing to warp: the map is one knot, constant
// ((m − 1) / 2 when n = 1, 0 when m = 1), and its derivative is 0.
struct TimeMap {
  std::vector<double> a, b;  // knots, strictly increasing in both

  // F(t); t is clamped to [a.front(), a.back()].
  double operator()(double t) const;
  // dF/dt on the piece holding t (the right-hand piece at a knot, the last
  // piece at the end), > 0; 0 for a single-knot map.
  double derivative(double t) const;
  // The map from B's frames to A's (swapped knots).
  TimeMap inverse() const { return TimeMap{b, a}; }
};

struct DtwOptions {
  // Sakoe–Chiba band: half-width in frames around the diagonal scaled to the
  // two lengths, >= 1; 0 means no band. Cells outside it are never visited.
  int band = 0;
  // Keep the path (one byte per visited cell, n × m without a band); without
  // it memory is O(m) besides the distance rows.
  bool want_path = true;
  // Rows of D computed at a time (memory block_rows × m floats).
  DistanceRunOptions run{.block_rows = 64, .threads = 0, .progress = {}};
  // Early abandoning: stop as soon as the distance is proven >= this value
  // and report +infinity. Every path crosses every row of the programme, and
  // costs only add up, so the final cost is at least the smallest cost of
  // any row; once that over n + m reaches the limit, nothing below it is
  // left. Decisions "distance < limit" are exactly those of the full
  // programme. Infinity (the default) never abandons.
  double abandon_at = std::numeric_limits<double>::infinity();
};

struct DtwResult {
  double distance = 0.0;                  // see the top of this file; +inf if abandoned
  bool abandoned = false;                 // stopped early (DtwOptions::abandon_at)
  std::vector<std::pair<int, int>> path;  // local frame pairs (i, j), if asked
  TimeMap map;                            // from the path, if asked
};

// DTW on a precomputed n × m matrix of pose distances D (row-major, not
// squared). Errors: n or m < 1, wrong size, band < 0.
Result<DtwResult> dtw(std::span<const float> distances, int n, int m,
                      const DtwOptions& options = {});

// DTW between frames [a_first, a_end) and [b_first, b_end) of one corpus
// (the segments' windows are the corpus's, see pose_features.h), computing
// D in row blocks (never the whole n × m block when the path is not wanted).
Result<DtwResult> dtw(const PoseFeatures& features, int a_first, int a_end, int b_first, int b_end,
                      const DtwOptions& options = {});

// The time map of a DTW path (see TimeMap). Precondition: a valid path.
TimeMap time_map_from_path(std::span<const std::pair<int, int>> path);

}  // namespace fg
