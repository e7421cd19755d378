#include "distance_prefix.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace fg::detail {

namespace {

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

}  // namespace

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

}  // namespace fg::detail
