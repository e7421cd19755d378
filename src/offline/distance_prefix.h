// The diagonal prefix sums of a tile and the closed form of the windows
// they complete, one product row at a time (distance_matrix.h).
#pragma once

#include "distance_tile_layout.h"

namespace fg::detail {

// Row f of the diagonal prefix sums P(f, b) = q(f, b) + P(f − 1, b − 1), q the
// per-frame-pair terms of C, S and E = −2Y (Y from the kernel, heights
// included; the float products plus, for C and S, the horizontal centroid
// part in double). `k` is row f of the strip's product planes (C, S, Y,
// kPlane apart), `col` the chunk's column data, `prev` and `cur` prefix rows
// f − 1 and f (C, S, E, kPrefixLd apart; P(f, b) at index b + 1, index 0 is
// P(f, −1) = 0). When `out` is set, window row a = f − W + 1 is finished on
// the way: its window sums are P(f, j + W − 1) − P(a − 1, j − 1) (`lo` =
// prefix row a − 1, or zeros), and the closed form goes to out[j]. Only
// columns b in [c0, c1) are done (window columns j = b − W + 1 >= 0), so
// that a tile can be swept in column panels that stay in L1. Prefixes along a diagonal of a tile
// stay below ~1e6 (W_j × frames × centroid²), where double keeps ~1e-10 absolute. Returns whether
// any out[j] is below kRefineBelow (a vectorised flag, so that callers need not scan the row
// again).
bool prefix_row(const Tile& t, int c0, int c1, const float* __restrict k,
                const double* __restrict col, const double* __restrict prev, double* __restrict cur,
                const double* __restrict lo, double xa, double za, double mxa, double mza,
                double selfa, float* __restrict out);

}  // namespace fg::detail
