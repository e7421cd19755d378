// One tile of the distance matrix: a block's frame rows against one column
// chunk, from the kernel's products (pair_products.h) through the prefix
// pass (distance_prefix.h) to finished distances, the near-zero ones
// recomputed (distance_refine.h) and the clip ends filled in.
#pragma once

#include <vector>

#include "distance_tile_layout.h"
#include "pair_products.h"

namespace fg::detail {

// Row-side features of the kernel (pair_products.h), [u − v | u | v | t | h]
// per frame, for frames [first, first + n).
struct RowFeatures {
  int first = 0;
  std::vector<float> data;  // n × (4K + 1)
};

// Fills `g` for frames [first, last).
void build_row_features(const PoseFeatures& pf, int first, int last, RowFeatures& g);

// One column chunk of the region: its output columns [g0, g1), the window
// starts [sb0, sb1] they need, and those windows' frames packed for the
// kernel. Built once per run and shared (read-only) by every row block.
struct ColumnChunk {
  int g0 = 0, g1 = 0, sb0 = 0, sb1 = 0;
  detail::PackedColumns packed;
  // Column data of the tile in double, kLd apart: by column frame b the
  // centroid cx, cy, cz (rows 0-2), by column window start the self term
  // and the window's mean centroid mx, mz (rows 3-5).
  detail::AlignedVector<double> centroids;
};

// The chunk of output columns [g0, g1) (inside [0, frame_count())).
void build_column_chunk(const PoseFeatures& pf, int g0, int g1, ColumnChunk& c);

// A maximal range of window starts inside one clip: [first, last].
struct Run {
  int first, last;
};

// A run of output columns [dst, dst + count) copied from window columns
// [src, src + count).
struct Segment {
  int dst, src, count;
};

// Per-thread scratch, grown on demand and reused across tiles.
struct Scratch {
  detail::AlignedVector<float> planes;   // the strip's C, S, Y products (kPlane apart)
  detail::AlignedVector<float> dw;       // staging rows (tiles across clip boundaries)
  detail::AlignedVector<double> prefix;  // ring of prefix rows (kPrefixRow apart), a zero row
  std::vector<Run> row_runs, col_runs;
  std::vector<unsigned char> row_valid;
  std::vector<int> row_frames;  // first frame of each window row, and an end
  std::vector<Segment> segments;
};

// Distances for frame rows [r0, r1) × the chunk's columns, written to out
// (row stride `stride`, column 0 = frame chunk.g0).
void compute_tile(const PoseFeatures& pf, const RowFeatures& rows_f, const ColumnChunk& chunk,
                  int r0, int r1, float* out, std::size_t stride, Scratch& sc);

}  // namespace fg::detail
