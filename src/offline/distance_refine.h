// The few pairs the float path cannot resolve (D under kRefineBelow),
// recomputed in double from the engine's own inputs.
#pragma once

#include "distance_tile_layout.h"

namespace fg::detail {

// D for the windows starting at si and sj in double, from the engine's own
// inputs (the float frame-centred features, products taken in double, and
// the double centroids): the fast path's decomposition without its float
// rounding of products and sums. For the few pairs under kRefineBelow.
double refined_distance(const PoseFeatures& pf, int si, int sj);

// Recomputes the entries o[0, n) of one window row (window start s, window
// columns from `first`) that are below kRefineBelow, except `self` (the
// window against itself; < 0 for none).
void refine_row(const PoseFeatures& pf, int s, int first, float* o, int n, int self);

}  // namespace fg::detail
