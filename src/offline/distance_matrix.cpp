#include "fatgraph/offline/distance_matrix.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "pair_products.h"

namespace fg {

namespace {

// The hot loops are compiled for several instruction sets and picked at run
// time, so one binary runs everywhere and still uses AVX-512 where it exists.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FG_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FG_CLONES
#endif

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

// Row-side features of the kernel (pair_products.h), [u − v | u | v | t | h]
// per frame, for frames [first, first + n).
struct RowFeatures {
  int first = 0;
  std::vector<float> data;  // n × (4K + 1)
};

void build_row_features(const PoseFeatures& pf, int first, int last, RowFeatures& g) {
  const auto K = static_cast<std::size_t>(pf.used_joint_count());
  const auto n = static_cast<std::size_t>(last - first);
  g.first = first;
  g.data.resize(n * (4 * K + 1));
  for (std::size_t f = 0; f < n; ++f) {
    const float* src = pf.frames().uvt.data() + (static_cast<std::size_t>(first) + f) * 3 * K;
    float* d = g.data.data() + f * (4 * K + 1);
    d[4 * K] = pf.frames().h[static_cast<std::size_t>(first) + f];
    for (std::size_t k = 0; k < K; ++k) {
      const float u = src[k], v = src[K + k], t = src[2 * K + k];
      d[k] = u - v;
      d[K + k] = u;
      d[2 * K + k] = v;
      d[3 * K + k] = t;
    }
  }
}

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

// One tile's constants.
struct Tile {
  bool avx512 = false;  // finish rows with finish_row_avx512
  double wj = 0.0;      // Σ w over joints
  double scale = 0.0;   // 1 / (W_t × height²)
  int window = 1;
};

// The finishing loop of prefix_row (below) by hand for AVX-512: eight pairs
// per step in double, the float tail on eight lanes, and the closed form's
// three divider operations (a root, a division, a root) replaced by
// reciprocal-root estimates with one Newton step each (relative error
// ~6e-9, under float rounding): the divider, shared by them, was the
// loop's bottleneck. Same arithmetic as the portable loop otherwise; tests
// run both against the reference.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FG_AVX512_FINISH 1
// GCC 12's _mm512_cvtps_pd starts from an undefined vector, which
// -Wmaybe-uninitialized reports (a known false positive in its headers).
#pragma GCC diagnostic push
#ifndef __clang__  // clang has no such warning, and -Werror refuses the unknown name
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// 1/√a to ~6e-9 relative: the 14-bit estimate and one Newton step.
__attribute__((target("avx512f,avx512vl,avx512dq,fma"), always_inline)) inline __m256 refined_rsqrt(
    __m256 a) {
  const __m256 y = _mm256_rsqrt14_ps(a);
  const __m256 hy = _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f), a), y);
  return _mm256_mul_ps(y, _mm256_fnmadd_ps(hy, y, _mm256_set1_ps(1.5f)));
}

// Loads of 8 doubles / floats; the masked forms only for a row's last step
// (unmasked ones fold into the arithmetic as memory operands).
template <bool kMasked>
__attribute__((target("avx512f,avx512vl,avx512dq,fma"), always_inline)) inline __m512d load8d(
    __mmask8 m, const double* p) {
  if constexpr (kMasked) return _mm512_maskz_loadu_pd(m, p);
  return _mm512_loadu_pd(p);
}
template <bool kMasked>
__attribute__((target("avx512f,avx512vl,avx512dq,fma"), always_inline)) inline __m512d load8f(
    __mmask8 m, const float* p) {
  if constexpr (kMasked) return _mm512_cvtps_pd(_mm256_maskz_loadu_ps(m, p));
  return _mm512_cvtps_pd(_mm256_loadu_ps(p));
}

struct FinishArgs {
  const float* kw;
  const double *cw, *pw, *lo, *sj;
  double* qw;
  float* out;
  double xa, za, mxa, mza, selfa;
  float scale;
};

// Eight window columns from j (the first `m` of them when kMasked); returns
// which are below kRefineBelow.
template <bool kMasked>
__attribute__((target("avx512f,avx512vl,avx512dq,fma"), always_inline)) inline __mmask8 finish8(
    const FinishArgs& a, int j, __mmask8 m) {
  const __m512d kc = load8f<kMasked>(m, a.kw + j);
  const __m512d ks = load8f<kMasked>(m, a.kw + kPlane + j);
  const __m512d ky = load8f<kMasked>(m, a.kw + 2 * kPlane + j);
  const __m512d cx = load8d<kMasked>(m, a.cw + j);
  const __m512d cz = load8d<kMasked>(m, a.cw + 2 * kLd + j);
  const __m512d vxa = _mm512_set1_pd(a.xa), vza = _mm512_set1_pd(a.za);
  const __m512d c = _mm512_add_pd(load8d<kMasked>(m, a.pw + j),
                                  _mm512_fmadd_pd(vxa, cx, _mm512_fmadd_pd(vza, cz, kc)));
  const __m512d s = _mm512_add_pd(load8d<kMasked>(m, a.pw + kPrefixLd + j),
                                  _mm512_fmadd_pd(vxa, cz, _mm512_fnmadd_pd(vza, cx, ks)));
  const __m512d e =
      _mm512_fmadd_pd(_mm512_set1_pd(-2.0), ky, load8d<kMasked>(m, a.pw + 2 * kPrefixLd + j));
  if constexpr (kMasked) {
    _mm512_mask_storeu_pd(a.qw + j, m, c);
    _mm512_mask_storeu_pd(a.qw + kPrefixLd + j, m, s);
    _mm512_mask_storeu_pd(a.qw + 2 * kPrefixLd + j, m, e);
  } else {
    _mm512_storeu_pd(a.qw + j, c);
    _mm512_storeu_pd(a.qw + kPrefixLd + j, s);
    _mm512_storeu_pd(a.qw + 2 * kPrefixLd + j, e);
  }
  const __m512d vmxa = _mm512_set1_pd(a.mxa), vmza = _mm512_set1_pd(a.mza);
  const __m512d mxb = load8d<kMasked>(m, a.sj + kLd + j);
  const __m512d mzb = load8d<kMasked>(m, a.sj + 2 * kLd + j);
  const __m512d cc = _mm512_fnmadd_pd(
      vmza, mzb, _mm512_fnmadd_pd(vmxa, mxb, _mm512_sub_pd(c, load8d<kMasked>(m, a.lo + j))));
  const __m512d ss = _mm512_fmadd_pd(
      vmza, mxb,
      _mm512_fnmadd_pd(vmxa, mzb, _mm512_sub_pd(s, load8d<kMasked>(m, a.lo + kPrefixLd + j))));
  const __m512d r2 = _mm512_fmadd_pd(ss, ss, _mm512_mul_pd(cc, cc));
  const __m512d p =
      _mm512_add_pd(_mm512_add_pd(_mm512_sub_pd(e, load8d<kMasked>(m, a.lo + 2 * kPrefixLd + j)),
                                  _mm512_set1_pd(a.selfa)),
                    load8d<kMasked>(m, a.sj + j));
  const __m512d num = _mm512_fnmadd_pd(_mm512_set1_pd(4.0), r2, _mm512_mul_pd(p, p));
  // den = P + 2√R; D = √(x / den) = x / √(x den) with x = num × scale.
  const __m256 tiny = _mm256_set1_ps(1e-30f);
  const __m256 r2f = _mm256_max_ps(_mm512_cvtpd_ps(r2), tiny);
  const __m256 den = _mm256_fmadd_ps(_mm256_set1_ps(2.0f), _mm256_mul_ps(r2f, refined_rsqrt(r2f)),
                                     _mm512_cvtpd_ps(p));
  const __m256 x = _mm256_max_ps(_mm256_mul_ps(_mm512_cvtpd_ps(num), _mm256_set1_ps(a.scale)),
                                 _mm256_setzero_ps());
  const __m256 d = _mm256_mul_ps(x, refined_rsqrt(_mm256_max_ps(_mm256_mul_ps(x, den), tiny)));
  if constexpr (kMasked)
    _mm256_mask_storeu_ps(a.out + j, m, d);
  else
    _mm256_storeu_ps(a.out + j, d);
  return static_cast<__mmask8>(_mm256_cmp_ps_mask(d, _mm256_set1_ps(kRefineBelow), _CMP_LT_OQ) & m);
}

__attribute__((target("avx512f,avx512vl,avx512dq,fma"))) bool finish_row_avx512(
    int j0, int j1, const FinishArgs& args) {
  // A local copy: stores through out and qw cannot alias it, so its fields
  // stay in registers.
  const FinishArgs a = args;
  __mmask8 below = 0;
  int j = j0;
  for (; j + 8 <= j1; j += 8) below |= finish8<false>(a, j, 0xFF);
  if (j < j1) below |= finish8<true>(a, j, static_cast<__mmask8>((1u << (j1 - j)) - 1u));
  return below != 0;
}
#pragma GCC diagnostic pop
#endif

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
FG_CLONES bool prefix_row(const Tile& t, int c0, int c1, const float* __restrict k,
                          const double* __restrict col, const double* __restrict prev,
                          double* __restrict cur, const double* __restrict lo, double xa, double za,
                          double mxa, double mza, double selfa, float* __restrict out) {
  const int w1 = t.window - 1;
  const int head = out == nullptr ? c1 : std::clamp(w1, c0, c1);
  if (c0 == 0) cur[0] = cur[kPrefixLd] = cur[2 * kPrefixLd] = 0.0;
  for (int b = c0; b < head; ++b) {
    const double cx = col[b], cz = col[2 * kLd + b];
    cur[b + 1] = prev[b] + (static_cast<double>(k[b]) + (xa * cx + za * cz));
    cur[kPrefixLd + b + 1] =
        prev[kPrefixLd + b] + (static_cast<double>(k[kPlane + b]) + (xa * cz - za * cx));
    cur[2 * kPrefixLd + b + 1] =
        prev[2 * kPrefixLd + b] - 2.0 * static_cast<double>(k[2 * kPlane + b]);
  }
  if (out == nullptr || head == c1) return false;
  const int j0 = head - w1, j1 = c1 - w1;
  // Streams at column b = j + W − 1 (products, centroids, prefix rows) and
  // at window column j (self, means, row a − 1, out).
  const float* kw = k + w1;
  const double* cw = col + w1;
  const double* pw = prev + w1;
  double* qw = cur + w1 + 1;
  const double* sj = col + 3 * kLd;
  const float scale = static_cast<float>(t.scale);
#ifdef FG_AVX512_FINISH
  if (t.avx512)
    return finish_row_avx512(
        j0, j1, FinishArgs{kw, cw, pw, lo, sj, qw, out, xa, za, mxa, mza, selfa, scale});
#endif
  int below = 0;
  for (int j = j0; j < j1; ++j) {
    const double cx = cw[j], cz = cw[2 * kLd + j];
    const double mxb = sj[kLd + j], mzb = sj[2 * kLd + j];
    const double c = pw[j] + (static_cast<double>(kw[j]) + (xa * cx + za * cz));
    const double s =
        pw[kPrefixLd + j] + (static_cast<double>(kw[kPlane + j]) + (xa * cz - za * cx));
    const double e = pw[2 * kPrefixLd + j] - 2.0 * static_cast<double>(kw[2 * kPlane + j]);
    qw[j] = c;
    qw[kPrefixLd + j] = s;
    qw[2 * kPrefixLd + j] = e;
    const double cc = (c - lo[j]) - (mxa * mxb + mza * mzb);
    const double ss = (s - lo[kPrefixLd + j]) - (mxa * mzb - mza * mxb);
    // m = P − 2√R with P = A + B − 2Y, R = C² + S² cancels badly in float
    // (m ≈ 0 for similar windows, P ≈ 4A). Exact rewrite without a double
    // root: m = (P² − 4R) / (P + 2√R); the numerator carries the cancellation
    // and is formed in double, the positive denominator only scales it, so
    // float (its root included) is enough there.
    const double r2 = cc * cc + ss * ss;
    const double p = (e - lo[2 * kPrefixLd + j]) + selfa + sj[j];
    const double num = p * p - 4.0 * r2;
    const float den = static_cast<float>(p) + 2.0f * std::sqrt(static_cast<float>(r2));
    const float m = static_cast<float>(num) / std::max(den, 1e-30f);
    const float d = std::sqrt(std::max(m, 0.0f) * scale);
    out[j] = d;
    below |= d < kRefineBelow ? 1 : 0;
  }
  return below != 0;
}

// D for the windows starting at si and sj in double, from the engine's own
// inputs (the float frame-centred features, products taken in double, and
// the double centroids): the fast path's decomposition without its float
// rounding of products and sums. For the few pairs under kRefineBelow.
double refined_distance(const PoseFeatures& pf, int si, int sj) {
  const auto& fr = pf.frames();
  const auto K = static_cast<std::size_t>(pf.used_joint_count());
  const int L = pf.window();
  double c = 0.0, s = 0.0, y = 0.0, cxz = 0.0, sxz = 0.0, dy2 = 0.0;
  for (int k = 0; k < L; ++k) {
    const auto fa = static_cast<std::size_t>(si + k), fb = static_cast<std::size_t>(sj + k);
    const float* p = fr.uvt.data() + fa * 3 * K;
    const float* q = fr.uvt.data() + fb * 3 * K;
    for (std::size_t j = 0; j < K; ++j) {
      const double u = p[j], v = p[K + j], t = p[2 * K + j];
      const double u2 = q[j], v2 = q[K + j], t2 = q[2 * K + j];
      c += u * u2 + v * v2;
      s += u * v2 - v * u2;
      y += t * t2;
    }
    cxz += fr.cx[fa] * fr.cx[fb] + fr.cz[fa] * fr.cz[fb];
    sxz += fr.cx[fa] * fr.cz[fb] - fr.cz[fa] * fr.cx[fb];
    const double dy = fr.cy[fa] - fr.cy[fb];
    dy2 += dy * dy;
  }
  const auto a = static_cast<std::size_t>(si), b = static_cast<std::size_t>(sj);
  const double wj = fr.weight_sum, wl = wj * L;
  c += wj * cxz - wl * (fr.mx[a] * fr.mx[b] + fr.mz[a] * fr.mz[b]);
  s += wj * sxz - wl * (fr.mx[a] * fr.mz[b] - fr.mz[a] * fr.mx[b]);
  const double m = fr.self[a] + fr.self[b] - 2.0 * y + wj * dy2 - 2.0 * std::hypot(c, s);
  return std::sqrt(std::max(m, 0.0) / wl) / pf.height();
}

// Recomputes the entries of one window row below kRefineBelow (except
// `self`, the window against itself). Such entries are rare and clustered,
// so the row is scanned 16 at a time with a branch-free test first.
// The first j in [from, n) with o[j] < kRefineBelow, or n (vectorised: a
// row is scanned whenever it holds one such pair, e.g. a window's twin in a
// repeated clip).
FG_CLONES int next_below(const float* __restrict o, int from, int n) {
  constexpr int kScan = 16;
  int j0 = from;
  for (; j0 + kScan <= n; j0 += kScan) {
    int hit = 0;
    for (int j = 0; j < kScan; ++j) hit |= o[j0 + j] < kRefineBelow ? 1 : 0;
    if (hit != 0) break;
  }
  for (; j0 < n; ++j0)
    if (o[j0] < kRefineBelow) return j0;
  return n;
}

void refine_row(const PoseFeatures& pf, int s, int first, float* o, int n, int self) {
  for (int j = next_below(o, 0, n); j < n; j = next_below(o, j + 1, n))
    if (j != self) o[j] = static_cast<float>(refined_distance(pf, s, first + j));
}

// The two block buffers (tens of MB for long corpora). Fresh anonymous
// pages, not a zero-filled vector: nothing reads them before the tiles
// write them, and on Linux transparent huge pages (where enabled) make one
// page fault per 2 MB instead of per 4 KB; repeated region calls (DTW, the
// benchmark's slabs) were spending half their time in faults and memset.
class BlockBuffer {
 public:
  explicit BlockBuffer(std::size_t floats) : bytes_(floats * sizeof(float)) {
#if defined(__linux__)
    if (bytes_ >= (std::size_t{4} << 20)) {
      void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p != MAP_FAILED) {
        madvise(p, bytes_, MADV_HUGEPAGE);  // advice only; failure is harmless
        data_ = static_cast<float*>(p);
        mapped_ = true;
        return;
      }
    }
#endif
    owned_ = std::make_unique_for_overwrite<float[]>(floats);
    data_ = owned_.get();
  }
  ~BlockBuffer() {
#if defined(__linux__)
    if (mapped_) munmap(data_, bytes_);
#endif
  }
  BlockBuffer(const BlockBuffer&) = delete;
  BlockBuffer& operator=(const BlockBuffer&) = delete;
  float* data() { return data_; }

 private:
  std::size_t bytes_;
  float* data_ = nullptr;
  bool mapped_ = false;
  std::unique_ptr<float[]> owned_;
};

// A maximal range of window starts inside one clip: [first, last].
struct Run {
  int first, last;
};

// Runs of valid window starts among [s0, s1].
void window_runs(const PoseFeatures& pf, int s0, int s1, std::vector<Run>& runs) {
  runs.clear();
  for (int c = pf.clip_of(s0); c < pf.clip_count() && pf.clip_first(c) <= s1; ++c) {
    const int first = std::max(s0, pf.clip_first(c));
    const int last = std::min(s1, pf.clip_first(c + 1) - pf.window());
    if (first <= last) runs.push_back({first, last});
  }
}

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

template <typename T>
void grow(std::vector<T, detail::CacheAligned<T>>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// Distances for frame rows [r0, r1) × the chunk's columns, written to out
// (row stride `stride`, column 0 = frame chunk.g0).
void compute_tile(const PoseFeatures& pf, const RowFeatures& rows_f, const ColumnChunk& chunk,
                  int r0, int r1, float* out, std::size_t stride, Scratch& sc) {
  const auto& fr = pf.frames();
  const int L = pf.window();
  const auto K = static_cast<std::size_t>(pf.used_joint_count());
  const int g0 = chunk.g0, g1 = chunk.g1, sb0 = chunk.sb0, sb1 = chunk.sb1;
  // Window starts that the rows need, and the frames under them.
  const int sa0 = pf.window_start(r0), sa1 = pf.window_start(r1 - 1);
  const int ma = sa1 - sa0 + L, nb = sb1 - sb0 + L;
  const float* ua = rows_f.data.data() + static_cast<std::size_t>(sa0 - rows_f.first) * (4 * K + 1);
  const detail::PackedColumns& packed = chunk.packed;
  grow(sc.planes, 3 * kPlane);

  Tile t;
  t.avx512 = packed.lanes == 16;
  t.wj = fr.weight_sum;
  const double wl = fr.weight_sum * L;
  t.scale = 1.0 / (wl * pf.height() * pf.height());
  t.window = L;

  const int nwin = sb1 - sb0 + 1;
  // Direct: the chunk lies in one clip, so output column i shows window
  // column clamp(i − shift, 0, nwin − 1) (the clip's first and last frames
  // repeat its end windows). A window row is then written straight into
  // the first output row that shows it, at column offset `shift`, and the
  // repeated edge columns are filled after; chunks of several short clips
  // go through the staging rows dw and are copied by segments.
  const bool direct = pf.clip_of(g0) == pf.clip_of(g1 - 1);
  int shift = 0;
  if (direct)
    while (shift + 1 < g1 - g0 && pf.window_start(g0 + shift + 1) == sb0) ++shift;
  // Window rows to output rows: row_frames[a] is the first frame in [r0, r1)
  // whose window starts at sa0 + a (frames of one window are consecutive).
  const int mrows = sa1 - sa0 + 1;
  sc.row_frames.assign(static_cast<std::size_t>(mrows) + 1, r1);
  for (int f = r1 - 1; f >= r0; --f)
    sc.row_frames[static_cast<std::size_t>(pf.window_start(f) - sa0)] = f;
  const auto ldw = static_cast<std::size_t>(nwin);
  if (!direct) {
    grow(sc.dw, static_cast<std::size_t>(mrows) * ldw);
    // Output columns to window columns in runs of consecutive windows (the
    // clip ends repeat their nearest full window), for the final copy.
    sc.segments.clear();
    const int n = g1 - g0;
    for (int g = 0; g < n;) {
      const int src = pf.window_start(g0 + g) - sb0;
      int e = g + 1;
      while (e < n && pf.window_start(g0 + e) - sb0 == src + (e - g)) ++e;
      sc.segments.push_back({g, src, e - g});
      g = e;
    }
  }

  // The ring holds a whole strip plus the W + 1 rows before it, so that the
  // strip can be swept panel by panel: a panel's first column needs row
  // f − 1 of the panel before, and its windows row a − 1.
  const auto ring = static_cast<std::size_t>(kStrip + L + 1);
  grow(sc.prefix, (ring + 1) * kPrefixRow);
  std::fill(sc.prefix.begin() + static_cast<std::ptrdiff_t>(ring * kPrefixRow),
            sc.prefix.begin() + static_cast<std::ptrdiff_t>((ring + 1) * kPrefixRow), 0.0);
  window_runs(pf, sa0, sa1, sc.row_runs);
  window_runs(pf, sb0, sb1, sc.col_runs);
  sc.row_valid.assign(static_cast<std::size_t>(mrows), 0);
  for (const Run& rr : sc.row_runs)
    std::fill(sc.row_valid.begin() + (rr.first - sa0), sc.row_valid.begin() + (rr.last - sa0 + 1),
              1);
  auto slot = [&](int f) {
    return sc.prefix.data() + (f < 0 ? ring : static_cast<std::size_t>(f) % ring) * kPrefixRow;
  };
  for (int f0 = 0; f0 < ma; f0 += kStrip) {
    const int rows = std::min(kStrip, ma - f0);
    detail::pair_products(ua + static_cast<std::size_t>(f0) * (4 * K + 1), rows, packed,
                          sc.planes.data(), sc.planes.data() + kPlane,
                          sc.planes.data() + 2 * kPlane, kLd);
    // Per row, which panels hold a pair under kRefineBelow (bit p: window
    // columns [p kPanel, (p + 1) kPanel)), so that only those are rescanned.
    std::uint32_t below[kStrip] = {};
    int panel = 0;
    // Panels start on window columns that are multiples of kPanel, so that
    // the streams indexed by window column are cache-line aligned.
    for (int c0 = 0; c0 < nb;) {
      const int c1 = std::min(nb, (c0 < L - 1 ? L - 1 : c0) + kPanel);
      for (int f = f0; f < f0 + rows; ++f) {
        const int a = f - L + 1;
        const bool finish = a >= 0 && sc.row_valid[static_cast<std::size_t>(a)] != 0;
        const std::size_t fg = static_cast<std::size_t>(sa0 + f);
        float* out_row = nullptr;
        double mxa = 0.0, mza = 0.0, selfa = 0.0;
        if (finish) {
          const int first_frame = sc.row_frames[static_cast<std::size_t>(a)];
          out_row = direct ? out + static_cast<std::size_t>(first_frame - r0) * stride + shift
                           : sc.dw.data() + static_cast<std::size_t>(a) * ldw;
          const auto sa = static_cast<std::size_t>(sa0 + a);
          mxa = fr.mx[sa] * wl;
          mza = fr.mz[sa] * wl;
          selfa = fr.self_e[sa];
        }
        if (prefix_row(t, c0, c1, sc.planes.data() + static_cast<std::size_t>(f - f0) * kLd,
                       chunk.centroids.data(), slot(f - 1), slot(f), slot(a - 1), fr.cx[fg] * t.wj,
                       fr.cz[fg] * t.wj, mxa, mza, selfa, out_row))
          below[f - f0] |= std::uint32_t{1} << panel;
      }
      c0 = c1;
      ++panel;
    }
    // The strip's finished window rows: recompute near-zero pairs, zero the
    // window against itself, repeat rows that several frames share.
    for (int f = f0; f < f0 + rows; ++f) {
      const int a = f - L + 1;
      if (a < 0 || sc.row_valid[static_cast<std::size_t>(a)] == 0) continue;
      const int first_frame = sc.row_frames[static_cast<std::size_t>(a)];
      float* row = out + static_cast<std::size_t>(first_frame - r0) * stride;
      float* out_row = direct ? row + shift : sc.dw.data() + static_cast<std::size_t>(a) * ldw;
      const int s = sa0 + a;
      for (const Run& cr : sc.col_runs) {
        float* o = out_row + (cr.first - sb0);
        const int n = cr.last - cr.first + 1;
        const int self = s >= cr.first && s <= cr.last ? s - cr.first : -1;
        for (std::uint32_t bits = below[f - f0]; bits != 0; bits &= bits - 1) {
          // The flagged panel's window columns, within this run.
          const int p0 = std::countr_zero(bits) * kPanel - (cr.first - sb0);
          const int lo = std::max(0, p0), hi = std::min(n, p0 + kPanel);
          if (lo < hi) refine_row(pf, s, cr.first + lo, o + lo, hi - lo, self - lo);
        }
        // A window against itself is exactly 0.
        if (self >= 0) o[self] = 0.0f;
      }
      if (direct) {
        // The clip's first and last columns repeat its end windows.
        std::fill(row, row + shift, row[shift]);
        std::fill(row + shift + nwin, row + (g1 - g0), row[shift + nwin - 1]);
        // Frames at a clip's start share its first window: repeat the row.
        for (int g = first_frame + 1; g < r1 && pf.window_start(g) == s; ++g)
          std::memcpy(out + static_cast<std::size_t>(g - r0) * stride, row,
                      static_cast<std::size_t>(g1 - g0) * sizeof(float));
      }
    }
  }
  if (direct) return;
  for (int f = r0; f < r1; ++f) {
    const float* src = sc.dw.data() + static_cast<std::size_t>(pf.window_start(f) - sa0) * ldw;
    float* dst = out + static_cast<std::size_t>(f - r0) * stride;
    for (const Segment& sg : sc.segments)
      std::memcpy(dst + sg.dst, src + sg.src, static_cast<std::size_t>(sg.count) * sizeof(float));
  }
}

}  // namespace

Status for_each_distance_block(const PoseFeatures& pf, const DistanceRegion& region,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options) {
  const int n = pf.frame_count();
  if (region.row_first < 0 || region.row_first > region.row_last || region.row_last > n ||
      region.col_first < 0 || region.col_first > region.col_last || region.col_last > n)
    return Error{"distance matrix", 0,
                 "region outside the corpus's " + std::to_string(n) + " frames"};
  if (options.block_rows < 1) return Error{"distance matrix", 0, "block_rows must be >= 1"};
  const int rows = region.row_last - region.row_first, cols = region.col_last - region.col_first;
  if (rows == 0 || cols == 0) return Ok{};

  // Column chunks of at most kChunk columns that follow the clips: a clip
  // longer than kChunk gets chunks of its own (split evenly), shorter
  // clips are packed together. Tiles inside one clip then write straight
  // into the block; only packed short clips need the staging row.
  std::vector<std::pair<int, int>> spans;
  {
    int open = -1, end = region.col_first;  // the chunk of short clips being packed
    for (int c = pf.clip_of(region.col_first);
         c < pf.clip_count() && pf.clip_first(c) < region.col_last; ++c) {
      const int a = std::max(region.col_first, pf.clip_first(c));
      const int e = std::min(region.col_last, pf.clip_first(c + 1));
      if (open >= 0 && (e - a > kChunk || e - open > kChunk)) {
        spans.emplace_back(open, a);
        open = -1;
      }
      if (e - a > kChunk) {
        const int pieces = (e - a + kChunk - 1) / kChunk;
        for (int q = 0; q < pieces; ++q)
          spans.emplace_back(a + (e - a) * q / pieces, a + (e - a) * (q + 1) / pieces);
      } else if (open < 0) {
        open = a;
      }
      end = e;
    }
    if (open >= 0) spans.emplace_back(open, end);
  }
  const int chunks = static_cast<int>(spans.size());
  const int block_rows = std::min(options.block_rows, rows);
  const int blocks = (rows + block_rows - 1) / block_rows;
  // One thread needs no pool (and must not start the shared one: the graph
  // build's DTWs run here by the thousand, one thread each).
  WorkerPool* pool = nullptr;
  int threads = 1;
  if (options.threads != 1) {
    pool = options.pool != nullptr ? options.pool : &WorkerPool::shared();
    threads = options.threads > 0 ? std::min(options.threads, pool->size()) : pool->size();
  }
  threads = std::min(threads, blocks * chunks);
  const std::size_t block_size =
      static_cast<std::size_t>(block_rows) * static_cast<std::size_t>(cols);
  BlockBuffer buffer(2 * block_size);

  // Kernel inputs, built once: row features for every row window, and each
  // column chunk's windows packed (the same for every row block).
  RowFeatures rows_f;
  build_row_features(pf, pf.window_start(region.row_first),
                     pf.window_start(region.row_last - 1) + pf.window(), rows_f);
  std::vector<ColumnChunk> column_chunks(static_cast<std::size_t>(chunks));
  for (int k = 0; k < chunks; ++k) {
    ColumnChunk& c = column_chunks[static_cast<std::size_t>(k)];
    c.g0 = spans[static_cast<std::size_t>(k)].first;
    c.g1 = spans[static_cast<std::size_t>(k)].second;
    c.sb0 = pf.window_start(c.g0);
    c.sb1 = pf.window_start(c.g1 - 1);
    const int nb = c.sb1 - c.sb0 + pf.window();
    detail::pack_columns(
        pf.frames().uvt.data() +
            static_cast<std::size_t>(c.sb0) * 3 * static_cast<std::size_t>(pf.used_joint_count()),
        pf.frames().h.data() + c.sb0, nb, pf.used_joint_count(), c.packed);
    const auto& fr = pf.frames();
    c.centroids.assign(6 * kLd, 0.0);
    for (int b = 0; b < nb; ++b) {
      const auto g = static_cast<std::size_t>(c.sb0 + b), i = static_cast<std::size_t>(b);
      c.centroids[i] = fr.cx[g];

      c.centroids[2 * kLd + i] = fr.cz[g];
      c.centroids[3 * kLd + i] = fr.self_e[g];
      c.centroids[4 * kLd + i] = fr.mx[g];
      c.centroids[5 * kLd + i] = fr.mz[g];
    }
  }

  // Tiles are numbered block by block and taken in order by every thread.
  // Two block buffers: while the calling thread hands out block b, the
  // others already fill block b + 1; no tile of block b + 2 starts before
  // block b is handed out (its buffer is then free again).
  const int total = blocks * chunks;
  std::atomic<int> next_tile{0};
  std::atomic<int> released{0};       // blocks handed out so far
  std::atomic<int> done[2] = {0, 0};  // tiles finished in each buffer
  auto run_tile = [&](int tile, Scratch& sc) {
    const int b = tile / chunks, k = tile % chunks;
    const int r0 = region.row_first + b * block_rows;
    const int r1 = std::min(region.row_last, r0 + block_rows);
    compute_tile(pf, rows_f, column_chunks[static_cast<std::size_t>(k)], r0, r1,
                 buffer.data() + static_cast<std::size_t>(b % 2) * block_size +
                     static_cast<std::size_t>(column_chunks[static_cast<std::size_t>(k)].g0 -
                                              region.col_first),
                 static_cast<std::size_t>(cols), sc);
    done[b % 2].fetch_add(1, std::memory_order_acq_rel);
    done[b % 2].notify_all();
  };
  // Task 0, on the calling thread, hands the blocks out in order and helps
  // meanwhile; the other tasks only compute tiles.
  auto compute_tiles = [&] {
    Scratch sc;
    for (int tile = next_tile.fetch_add(1); tile < total; tile = next_tile.fetch_add(1)) {
      const int b = tile / chunks;
      for (int r = released.load(std::memory_order_acquire); b >= r + 2;
           r = released.load(std::memory_order_acquire))
        released.wait(r);
      run_tile(tile, sc);
    }
  };
  auto hand_out_blocks = [&] {
    Scratch sc;
    for (int b = 0; b < blocks; ++b) {
      std::atomic<int>& finished = done[b % 2];
      for (;;) {
        const int d = finished.load(std::memory_order_acquire);
        if (d == chunks) break;
        // Help with blocks b and b + 1 (whose buffer is free); otherwise wait.
        int tile = next_tile.load();
        if (tile < total && tile / chunks <= b + 1) {
          if (next_tile.compare_exchange_weak(tile, tile + 1)) run_tile(tile, sc);
          continue;
        }
        finished.wait(d);
      }
      const int r0 = region.row_first + b * block_rows;
      const int r1 = std::min(region.row_last, r0 + block_rows);
      block(DistanceBlock{r0, r1 - r0, region.col_first, cols,
                          buffer.data() + static_cast<std::size_t>(b % 2) * block_size,
                          static_cast<std::size_t>(cols)});
      if (options.progress) options.progress(static_cast<double>(b + 1) / blocks);
      finished.store(0, std::memory_order_relaxed);
      released.store(b + 1, std::memory_order_release);
      released.notify_all();
    }
  };
  // WorkerPool::run runs task 0 on this thread, and tile tasks wait for it
  // only, as its contract allows.
  if (pool == nullptr || threads == 1)
    hand_out_blocks();
  else
    pool->run(threads, [&](int task, int) {
      if (task == 0)
        hand_out_blocks();
      else
        compute_tiles();
    });
  return Ok{};
}

Status for_each_distance_block(const PoseFeatures& pf,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options) {
  return for_each_distance_block(pf, DistanceRegion{0, pf.frame_count(), 0, pf.frame_count()},
                                 block, options);
}

Result<std::vector<float>> distance_matrix(const PoseFeatures& pf,
                                           const DistanceRunOptions& options) {
  const int n = pf.frame_count();
  if (n > kMaxFullMatrixFrames)
    return Error{"distance matrix", 0,
                 std::to_string(n) + " frames is too many for the full matrix (at most " +
                     std::to_string(kMaxFullMatrixFrames) + "); stream it in row blocks"};
  std::vector<float> d(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  auto status = for_each_distance_block(
      pf,
      [&](const DistanceBlock& b) {
        for (int r = 0; r < b.row_count; ++r)
          std::memcpy(
              d.data() + static_cast<std::size_t>(b.first_row + r) * static_cast<std::size_t>(n),
              b.values + static_cast<std::size_t>(r) * b.stride,
              static_cast<std::size_t>(n) * sizeof(float));
      },
      options);
  if (!status) return status.error();
  return d;
}

namespace {

// The raw sums of the closed form for frames i and j, in double.
struct WindowSums {
  double wt = 0, x = 0, z = 0, x2 = 0, z2 = 0, a = 0, b = 0, xx = 0, xz = 0, y = 0;
  double c() const { return xx - (x * x2 + z * z2) / wt; }
  double s() const { return xz - (x * z2 - z * x2) / wt; }
  double min_sum() const {
    const double aa = a - (x * x + z * z) / wt, bb = b - (x2 * x2 + z2 * z2) / wt;
    return aa + bb - 2.0 * y - 2.0 * std::hypot(c(), s());
  }
};

WindowSums start_sums(const PoseFeatures& pf, int si, int sj) {
  WindowSums r;
  for (int k = 0; k < pf.window(); ++k) {
    for (int q = 0; q < pf.joint_count(); ++q) {
      const double w = pf.joint_weights()[static_cast<std::size_t>(q)];
      if (w == 0.0) continue;
      const Vec3 p = pf.position(si + k, q), p2 = pf.position(sj + k, q);
      const double x = p.x, y = p.y, z = p.z, x2 = p2.x, y2 = p2.y, z2 = p2.z;
      r.wt += w;
      r.x += w * x;
      r.z += w * z;
      r.x2 += w * x2;
      r.z2 += w * z2;
      r.a += w * (x * x + y * y + z * z);
      r.b += w * (x2 * x2 + y2 * y2 + z2 * z2);
      r.xx += w * (x * x2 + z * z2);
      r.xz += w * (x * z2 - z * x2);
      r.y += w * y * y2;
    }
  }
  return r;
}

WindowSums window_sums(const PoseFeatures& pf, int i, int j) {
  return start_sums(pf, pf.window_start(i), pf.window_start(j));
}

double exact_window_distance(const PoseFeatures& pf, int si, int sj) {
  const WindowSums r = start_sums(pf, si, sj);
  return std::sqrt(std::max(r.min_sum(), 0.0) / r.wt) / pf.height();
}

}  // namespace

double reference_distance(const PoseFeatures& pf, int i, int j) {
  return exact_window_distance(pf, pf.window_start(i), pf.window_start(j));
}

WindowAlignment reference_alignment(const PoseFeatures& pf, int i, int j) {
  const WindowSums r = window_sums(pf, i, j);
  WindowAlignment al;
  al.theta = std::atan2(r.s(), r.c());
  const double c = std::cos(al.theta), s = std::sin(al.theta);
  // T(p') = R_θ p' + (x0, 0, z0) with R_θ (x, z) = (x c + z s, −x s + z c).
  al.x0 = (r.x - (c * r.x2 + s * r.z2)) / r.wt;
  al.z0 = (r.z - (-s * r.x2 + c * r.z2)) / r.wt;
  al.min_sum = r.min_sum();
  return al;
}

}  // namespace fg
