// Internal to the distance engine (distance_matrix.cpp): the per-frame-pair
// sums of products of a tile, computed by one fused SIMD kernel instead of
// four small SGEMMs.
//
// Why a kernel of our own: the four products share their inputs and their
// inner size is only the weighted joint count K (about 20), where a BLAS
// spends much of its time packing and writing four separate result tiles to
// memory; the distance needs only three combinations of them. Here all four
// accumulate in registers and only C, S and Y are stored, for a strip of a
// few rows that stays in the L1/L2 cache until the prefix pass reads it.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace fg::detail {

// Frame features, K floats per part and one more (see RowFeatures in
// distance_matrix.cpp): row side r = [u − v | u | v | t | h], column side
// [u | v − u | u + v | t | h] (h: the centroid height term). For row frame f
// and column frame b the kernel computes
//   k1 = (u − v)·u',  k2 = u·(v' − u'),  k3 = v·(u' + v'),  y = t·t' + h h'
// and stores C = k1 + k3 = u·u' + v·v', S = k1 + k2 = u·v' − v·u', Y = y.

// Cache-line aligned storage: the kernel's 64-byte loads and stores would
// otherwise straddle two lines three times in four.
template <typename T>
struct CacheAligned {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheAligned() = default;
  template <typename U>
  CacheAligned(const CacheAligned<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <typename U>
  bool operator==(const CacheAligned<U>&) const {
    return true;
  }
};
template <typename T>
using AlignedVector = std::vector<T, CacheAligned<T>>;

// The column side of a tile, packed for the kernel: groups of `lanes`
// columns, per group and joint the four parts as `lanes` consecutive floats
// (zero past the last column), then the `lanes` values of h.
struct PackedColumns {
  int lanes = 0;
  int columns = 0;
  int groups = 0;
  int joints = 0;
  AlignedVector<float> data;  // groups × (joints × 4 + 1) × lanes
};

// Lanes of the kernel in use: the widest this CPU runs (16 with AVX-512, 8
// with AVX2 and FMA, else 4), or the width forced for tests.
int pair_product_lanes();

// For tests of every kernel on one machine: forces 4, 8 or 16 lanes (capped
// at what the CPU runs; 0 restores the automatic choice). Not thread-safe
// against a running distance computation.
void force_pair_product_lanes(int lanes);

// Packs `columns` frames of PoseFeatures::Frames::uvt (3K floats each,
// [u | v | t], consecutive) and their h values as the column side
// [u | v − u | u + v | t | h].
void pack_columns(const float* uvt, const float* h, int columns, int joints, PackedColumns& packed);

// C, S and Y for `rows` row frames (4K + 1 floats each, consecutive) against all
// packed columns, into c, s, y (row stride `ld` >= packed.groups × lanes;
// the padding columns get 0).
void pair_products(const float* row_features, int rows, const PackedColumns& packed, float* c,
                   float* s, float* y, std::size_t ld);

}  // namespace fg::detail
