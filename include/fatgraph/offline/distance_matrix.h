// The frame-to-frame distance matrix of a corpus (Kovar, Gleicher & Pighin
// 2002), computed at close to GEMM speed and handed out in row blocks, so
// that no caller needs the N × N matrix in memory.
//
// The distance. Frames i and j stand for their windows (pose_features.h):
// point clouds p_k (k over the W window frames × the joints, weight w_k) and
// p'_k. With T a rotation by θ about the vertical Y axis followed by a
// translation (x0, 0, z0) in the floor plane,
//   m(i, j) = min over θ, x0, z0 of  Σ_k w_k |p_k − T(p'_k)|²
// has the closed form (W_t = Σ_k w_k over the window, X = Σ w x, Z = Σ w z):
//   C = Σ w (x x' + z z') − (X X' + Z Z') / W_t
//   S = Σ w (x z' − z x') − (X Z' − Z X') / W_t
//   A = Σ w |p|²  − (X² + Z²) / W_t,   B likewise for p',   Y = Σ w y y'
//   m = A + B − 2 Y − 2 √(C² + S²)          (at θ = atan2(S, C))
// and the reported, dimensionless distance is the RMS point distance over
// the character's height:
//   D(i, j) = √(max(m, 0) / W_t) / height.
// D(i, i) = 0, D(i, j) = D(j, i); pairs from different clips are valid.
//
// How it is fast. C, S and the y part of Y are sums over window frames of
// per-frame sums of products, i.e. matrix products of per-frame feature
// matrices (C and S as one complex product with three real ones, 4
// multiply-adds per joint and frame pair), computed by one fused SIMD kernel
// (AVX-512, AVX2 or portable, picked at run time) and followed by sums along
// the diagonals over the window (diagonal prefix sums in double, O(1) per
// pair). Features are centred per frame on the frame's own weighted
// centroid, so that float32 only ever sees coordinates of about a metre
// around the body; the horizontal centroid terms are added per pair in
// double precision. Work runs in tiles on a pool of threads started once
// (all cores unless told otherwise). docs/distance.md has the details and
// the measurements.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/pose_features.h"

namespace fg {

// A block of rows of the matrix (or of a rectangular region of it):
// value(r, c) = D(first_row + r, first_col + c).
struct DistanceBlock {
  int first_row = 0;
  int row_count = 0;
  int first_col = 0;
  int col_count = 0;
  const float* values = nullptr;  // row_count rows of `stride` floats
  std::size_t stride = 0;
  float value(int r, int c) const {
    return values[static_cast<std::size_t>(r) * stride + static_cast<std::size_t>(c)];
  }
};

struct DistanceRunOptions {
  // Frame rows per block handed to the callback (>= 1). Memory is about
  // 2 × block_rows × columns × 4 bytes (the block handed out and the next
  // one, computed meanwhile), plus about 1.3 MB per thread and 0.5 KB per
  // column frame (the kernel's packed columns, shared).
  int block_rows = 256;
  // At most this many threads compute, the calling thread included; 0 = all
  // of `pool`'s. 1 computes on the calling thread alone and leaves the pool
  // untouched.
  int threads = 0;
  // Where the other threads come from: a pool of the caller's (e.g. one
  // sized by the user), or nullptr for WorkerPool::shared() (every core,
  // started on first use). Threads are never started per call.
  WorkerPool* pool = nullptr;
  // Called after each block with the fraction done in (0, 1]; may be empty.
  std::function<void(double)> progress;
};

// Region [row_first, row_end) × [col_first, col_end) of global frames.
struct DistanceRegion {
  int row_first = 0, row_end = 0;
  int col_first = 0, col_end = 0;
};

// Computes D over `region` and calls `block` once per block of rows, in
// increasing row order, from the calling thread. The block's memory is only
// valid during the call. Errors: a region outside [0, frame_count()).
Status for_each_distance_block(const PoseFeatures& features, const DistanceRegion& region,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options = {});

// The same over the whole matrix.
Status for_each_distance_block(const PoseFeatures& features,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options = {});

// Largest N the full-matrix convenience call accepts (N² floats = 1.6 GB).
inline constexpr int kMaxFullMatrixFrames = 20000;

// The whole N × N matrix, row-major (small corpora; errors above
// kMaxFullMatrixFrames frames).
Result<std::vector<float>> distance_matrix(const PoseFeatures& features,
                                           const DistanceRunOptions& options = {});

}  // namespace fg
