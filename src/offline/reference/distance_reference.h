// The distance matrix's reference (offline/distance_matrix.h): the closed
// form evaluated pair by pair in double, for the tests and `fatgraph bench
// distance` to measure the fast engine against. Not installed: it is not a
// part of the library's interface.
#pragma once

#include "fatgraph/offline/pose_features.h"

namespace fg {

// Reference implementation: the formula of distance_matrix.h evaluated pair
// by pair, in double, straight from the global positions (no centring, no GEMM). Slow
// (O(W × joints) per pair); for tests and the benchmark. Precondition: i, j in
// [0, frame_count()).
double reference_distance(const PoseFeatures& features, int i, int j);

// The optimal alignment of the reference: θ (radians, rotation about +Y
// applied to j's window) and the floor translation (x0, z0) in metres, such
// that Σ w |p − T(p')|² is minimal; for tests of the closed form.
struct WindowAlignment {
  double theta = 0.0, x0 = 0.0, z0 = 0.0;
  double min_sum = 0.0;  // m(i, j), metres² × weight
};
WindowAlignment reference_alignment(const PoseFeatures& features, int i, int j);

}  // namespace fg
