// The distance engine's tile layout (distance_matrix.h, "How it is fast"):
// the sizes of a tile, the fixed strides of its arrays, the threshold under
// which pairs are recomputed in double, and the per-tile constants. Shared by
// the tile loop (distance_tile.cpp), the prefix pass (distance_prefix.cpp) and
// the recompute (distance_refine.cpp).
#pragma once

#include <cstddef>

#include "fatgraph/offline/pose_features.h"

// The hot loops are compiled for several instruction sets and picked at run
// time, so one binary runs everywhere and still uses AVX-512 where it exists.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FG_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FG_CLONES
#endif

namespace fg::detail {

// Distances below this are recomputed pair by pair in double. The float
// products' rounding leaves an error of about 1e-8 height² in m / W_t, i.e.
// about 5e-9 / D in D: measured without any recompute (CMU 144_03, two SNU
// tennis takes, every pair against the reference) at most 2e-5 for D in
// [1e-4, 3e-4] and 1.3e-5 in [3e-4, 1e-3], growing towards 1e-4 only as
// D -> 0. Below 3e-4 (0.5 mm RMS on a 1.7 m character: near-still poses,
// about 1 pair in 5,000 on real data) the double path takes over; a window
// against itself is exactly 0 without it.
constexpr float kRefineBelow = 3e-4f;

// Column-chunk width (frames, at most) of one tile, and the rows of the
// tile whose products are held at once (a strip: 3 × kStrip × (kChunk + W)
// floats, about 150 KB, stays in L2 until the prefix pass has read it).
constexpr int kChunk = 512;
constexpr int kStrip = 24;
// Columns of the prefix pass per sweep: a panel's prefix rows, products and
// column data stay in L1 while the strip's rows go over it.
constexpr int kPanel = 128;

// Fixed strides of the per-tile arrays: the three quantities of a prefix
// row, the three product planes of a strip and the six column arrays each
// lie a compile-time distance apart, so the per-pair loops address them
// from a few base pointers. A tile has at most kChunk + W − 1 <=
// kTileColumns column frames (kMaxWindowFrames bounds W).
constexpr int kTileColumns = 1024;
static_assert(kChunk + kMaxWindowFrames - 1 <= kTileColumns);
static_assert(kTileColumns / kPanel + 1 <= 32);  // panel flags fit a 32-bit mask
// Row strides are padded off powers of two: rows 4 KB apart map onto the
// same L1 sets, and the kernel's 18 stores per register block then evicted
// each other (1.55 against 1.29 ns per pair, measured alone).
constexpr std::size_t kLd = kTileColumns + 16;        // floats / doubles per array row
constexpr std::size_t kPlane = kStrip * kLd;          // one product plane of a strip
constexpr std::size_t kPrefixLd = kTileColumns + 24;  // one quantity of a prefix row
constexpr std::size_t kPrefixRow = 3 * kPrefixLd;     // C, S, E of one prefix row

// One tile's constants.
struct Tile {
  bool avx512 = false;  // finish rows with finish_row_avx512
  double wj = 0.0;      // Σ w over joints
  double scale = 0.0;   // 1 / (W_t × height²)
  int window = 1;
};

}  // namespace fg::detail
