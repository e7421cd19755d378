#include "pair_products.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <vector>

namespace fg::detail {

namespace {

// GCC/Clang vector types of L floats; the compiler maps them onto the
// registers of the target each kernel below is compiled for.
template <int L>
struct Vec;
template <>
struct Vec<4> {
  typedef float type __attribute__((vector_size(16)));
};
template <>
struct Vec<8> {
  typedef float type __attribute__((vector_size(32)));
};
template <>
struct Vec<16> {
  typedef float type __attribute__((vector_size(64)));
};

// One register block: MR row frames × L column frames, the four products
// accumulated over the K joints in 4 × MR vector registers (the column parts
// are loaded once per joint and reused by every row; each row's scalar is
// broadcast). MR is chosen so that accumulators plus the four column
// vectors fit the register file: 6 with 32 registers (AVX-512), 3 with 16.
// `block` holds the rows packed for this loop: per joint the 4 × MR scalars
// [row][part], then the MR heights, so one pointer with constant offsets
// reaches them all.
template <int L, int MR>
[[gnu::always_inline]] inline void register_block(const float* __restrict block, int K,
                                                  const float* __restrict group,
                                                  float* __restrict c, float* __restrict s,
                                                  float* __restrict y, std::size_t ld) {
  using V = typename Vec<L>::type;
  const auto k = static_cast<std::size_t>(K);
  V acc[MR][4];
#pragma GCC unroll 16
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int q = 0; q < 4; ++q) acc[r][q] = V{};
  for (std::size_t j = 0; j < k; ++j) {
    // Four separate loads (one array would go through the stack).
    const float* g = group + j * 4 * L;
    const float* a = block + j * 4 * MR;
    V c0, c1, c2, c3;
    std::memcpy(&c0, g, sizeof c0);
    std::memcpy(&c1, g + L, sizeof c1);
    std::memcpy(&c2, g + 2 * L, sizeof c2);
    std::memcpy(&c3, g + 3 * L, sizeof c3);
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      acc[r][0] += a[4 * r] * c0;
      acc[r][1] += a[4 * r + 1] * c1;
      acc[r][2] += a[4 * r + 2] * c2;
      acc[r][3] += a[4 * r + 3] * c3;
    }
  }
  {
    // The centroid heights: one more term of y.
    V h;
    std::memcpy(&h, group + k * 4 * L, sizeof h);
    const float* a = block + k * 4 * MR;
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) acc[r][3] += a[r] * h;
  }
#pragma GCC unroll 16
  for (int r = 0; r < MR; ++r) {
    const V cc = acc[r][0] + acc[r][2];
    const V ss = acc[r][0] + acc[r][1];
    const std::size_t o = static_cast<std::size_t>(r) * ld;
    std::memcpy(c + o, &cc, sizeof cc);
    std::memcpy(s + o, &ss, sizeof ss);
    std::memcpy(y + o, &acc[r][3], sizeof cc);
  }
}

// Packs rows [r, r + mr) (4K + 1 floats each) into the register-block layout.
inline void pack_rows(const float* rows, int r, int mr, std::size_t k, float* dst) {
  for (std::size_t j = 0; j < k; ++j)
    for (int i = 0; i < mr; ++i)
      for (std::size_t q = 0; q < 4; ++q)
        dst[(j * static_cast<std::size_t>(mr) + static_cast<std::size_t>(i)) * 4 + q] =
            rows[static_cast<std::size_t>(r + i) * (4 * k + 1) + q * k + j];
  for (int i = 0; i < mr; ++i)
    dst[k * 4 * static_cast<std::size_t>(mr) + static_cast<std::size_t>(i)] =
        rows[static_cast<std::size_t>(r + i) * (4 * k + 1) + 4 * k];
}

// register_block<L, rows> for a run-time rows in [1, MAX].
template <int L, int MAX>
[[gnu::always_inline]] inline void narrow_block(int rows, const float* block, int K,
                                                const float* group, float* c, float* s, float* y,
                                                std::size_t ld) {
  if constexpr (MAX >= 1) {
    if (rows == MAX) return register_block<L, MAX>(block, K, group, c, s, y, ld);
    narrow_block<L, MAX - 1>(rows, block, K, group, c, s, y, ld);
  }
}

// The rows in blocks of MR (the last block narrower), column group by column
// group: a group's packed parts ((4K + 1) × L floats, a few KB) stay in L1
// while every row block of the strip uses them.
template <int L, int MR>
[[gnu::always_inline]] inline void products(const float* rows, int nrows, const PackedColumns& p,
                                            float* c, float* s, float* y, std::size_t ld) {
  const auto k = static_cast<std::size_t>(p.joints);
  const std::size_t per_row = 4 * k + 1;
  // The strip's rows, packed once per call (per thread, reused).
  thread_local std::vector<float> packed;
  packed.resize(static_cast<std::size_t>(nrows) * per_row);
  const int full = nrows / MR * MR, rest = nrows - full;
  for (int r = 0; r < nrows; r += MR)
    pack_rows(rows, r, std::min(MR, nrows - r), k,
              packed.data() + static_cast<std::size_t>(r) * per_row);
  for (int g = 0; g < p.groups; ++g) {
    const float* group = p.data.data() + static_cast<std::size_t>(g) * per_row * L;
    const std::size_t col = static_cast<std::size_t>(g) * L;
    for (int r = 0; r < full; r += MR) {
      const std::size_t o = static_cast<std::size_t>(r) * ld + col;
      register_block<L, MR>(packed.data() + static_cast<std::size_t>(r) * per_row, p.joints, group,
                            c + o, s + o, y + o, ld);
    }
    if (rest == 0) continue;
    const float* a = packed.data() + static_cast<std::size_t>(full) * per_row;
    const std::size_t o = static_cast<std::size_t>(full) * ld + col;
    // One narrower block for the remaining rows (fewer than MR).
    narrow_block<L, MR - 1>(rest, a, p.joints, group, c + o, s + o, y + o, ld);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FG_X86_KERNELS 1
__attribute__((target("avx512f"))) void products_avx512(const float* rows, int nrows,
                                                        const PackedColumns& p, float* c, float* s,
                                                        float* y, std::size_t ld) {
  products<16, 6>(rows, nrows, p, c, s, y, ld);
}
__attribute__((target("avx2,fma"))) void products_avx2(const float* rows, int nrows,
                                                       const PackedColumns& p, float* c, float* s,
                                                       float* y, std::size_t ld) {
  products<8, 3>(rows, nrows, p, c, s, y, ld);
}
#endif

}  // namespace

namespace {

int widest_lanes() {
#ifdef FG_X86_KERNELS
  // 16 lanes also means the AVX-512 finishing loop of distance_matrix.cpp,
  // which uses the VL and DQ extensions (every AVX-512 CPU since 2017).
  static const int lanes =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
              __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("fma")
          ? 16
      : __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? 8
                                                                        : 4;
  return lanes;
#else
  return 4;
#endif
}

std::atomic<int> forced_lanes{0};

}  // namespace

int pair_product_lanes() {
  const int forced = forced_lanes.load(std::memory_order_relaxed);
  return forced > 0 ? std::min(forced, widest_lanes()) : widest_lanes();
}

void force_pair_product_lanes(int lanes) {
  forced_lanes.store(lanes == 4 || lanes == 8 || lanes == 16 ? lanes : 0,
                     std::memory_order_relaxed);
}

void pack_columns(const float* uvt, const float* h, int columns, int joints, PackedColumns& p) {
  const int L = pair_product_lanes();
  p.lanes = L;
  p.columns = columns;
  p.joints = joints;
  p.groups = (columns + L - 1) / L;
  const auto k = static_cast<std::size_t>(joints);
  const auto l = static_cast<std::size_t>(L);
  p.data.assign(static_cast<std::size_t>(p.groups) * (4 * k + 1) * l, 0.0f);
  for (int b = 0; b < columns; ++b) {
    const float* src = uvt + static_cast<std::size_t>(b) * 3 * k;
    float* dst = p.data.data() + static_cast<std::size_t>(b / L) * (4 * k + 1) * l +
                 static_cast<std::size_t>(b % L);
    dst[4 * k * l] = h[b];
    for (std::size_t j = 0; j < k; ++j) {
      const float u = src[j], v = src[k + j], t = src[2 * k + j];
      dst[(j * 4 + 0) * l] = u;
      dst[(j * 4 + 1) * l] = v - u;
      dst[(j * 4 + 2) * l] = u + v;
      dst[(j * 4 + 3) * l] = t;
    }
  }
}

void pair_products(const float* rows, int nrows, const PackedColumns& p, float* c, float* s,
                   float* y, std::size_t ld) {
#ifdef FG_X86_KERNELS
  if (p.lanes == 16) return products_avx512(rows, nrows, p, c, s, y, ld);
  if (p.lanes == 8) return products_avx2(rows, nrows, p, c, s, y, ld);
#endif
  products<4, 3>(rows, nrows, p, c, s, y, ld);
}

}  // namespace fg::detail
