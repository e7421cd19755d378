#include "pose_kernels.h"

#include <algorithm>
#include <cmath>

namespace fg::rt::detail {

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(FATGRAPH_NO_CLONES)
// One build, wider vectors where the CPU has them. No FMA contraction (ISO
// mode), so every clone gives bit-identical results.
#define FG_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FG_SIMD_CLONES
#endif

FG_SIMD_CLONES void accumulate_member(const float* __restrict a, const float* __restrict b, float u,
                                      float w, const float* __restrict v, float* __restrict acc,
                                      std::size_t stride) {
  const float *aw = a, *ax = a + stride, *ay = a + 2 * stride, *az = a + 3 * stride;
  const float *bw = b, *bx = b + stride, *by = b + 2 * stride, *bz = b + 3 * stride;
  const float *vw = v, *vx = v + stride, *vy = v + 2 * stride, *vz = v + 3 * stride;
  float *cw = acc, *cx = acc + stride, *cy = acc + 2 * stride, *cz = acc + 3 * stride;
  for (std::size_t j = 0; j < stride; ++j) {
    const float qw = aw[j] + u * (bw[j] - aw[j]);
    const float qx = ax[j] + u * (bx[j] - ax[j]);
    const float qy = ay[j] + u * (by[j] - ay[j]);
    const float qz = az[j] + u * (bz[j] - az[j]);
    const float d = w * (qw * vw[j] + qx * vx[j] + qy * vy[j] + qz * vz[j]);
    cw[j] += d * qw;
    cx[j] += d * qx;
    cy[j] += d * qy;
    cz[j] += d * qz;
  }
}

FG_SIMD_CLONES void normalize_all(const float* __restrict acc, float* __restrict out,
                                  std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    const float n2 = acc[j] * acc[j] + acc[stride + j] * acc[stride + j] +
                     acc[2 * stride + j] * acc[2 * stride + j] +
                     acc[3 * stride + j] * acc[3 * stride + j];
    // A zero sum (impossible for a start near the samples) gives identity.
    const float s = n2 > 0.0f ? 1.0f / std::sqrt(n2) : 0.0f;
    out[j] = n2 > 0.0f ? acc[j] * s : 1.0f;
    out[stride + j] = acc[stride + j] * s;
    out[2 * stride + j] = acc[2 * stride + j] * s;
    out[3 * stride + j] = acc[3 * stride + j] * s;
  }
}

float blend_members(const Asset& asset, const std::int32_t* members, const float* weights,
                    std::size_t count, float t, int ref_last, const float* start, float* out,
                    float* accumulator, std::int32_t* frames, float* fractions, int iterations) {
  const auto stride = static_cast<std::size_t>(asset.joint_stride());
  float h = 0.0f;
  for (std::size_t k = 0; k < count; ++k) {
    locate(asset, members[k], t, ref_last, frames[k], fractions[k]);
    const RootSample& p = asset.roots()[static_cast<std::size_t>(frames[k])];
    const RootSample& q = asset.roots()[static_cast<std::size_t>(frames[k]) + 1];
    h += weights[k] * (p.height + fractions[k] * (q.height - p.height));
  }
  // Consecutive frames of a segment share a hemisphere (the compiler makes
  // it so), so the lerp between them needs no sign test; the power step is
  // indifferent to the sign across members.
  const float* v = start;
  const std::size_t frame_floats = 4 * stride;
  for (int it = 0; it < iterations; ++it) {
    std::fill(accumulator, accumulator + frame_floats, 0.0f);
    for (std::size_t k = 0; k < count; ++k) {
      const float* a =
          asset.rotations().data() + static_cast<std::size_t>(frames[k]) * frame_floats;
      accumulate_member(a, a + frame_floats, fractions[k], weights[k], v, accumulator, stride);
    }
    normalize_all(accumulator, out, stride);
    v = out;
  }
  return h;
}

// M += w q qᵀ for every joint (its 10 distinct entries, stride apart).
FG_SIMD_CLONES void accumulate_moments(const float* __restrict a, const float* __restrict b,
                                       float u, float w, float* __restrict m, std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    float q[4];
    for (std::size_t c = 0; c < 4; ++c)
      q[c] = a[c * stride + j] + u * (b[c * stride + j] - a[c * stride + j]);
    std::size_t e = 0;
    for (std::size_t r = 0; r < 4; ++r)
      for (std::size_t c = r; c < 4; ++c, ++e) m[e * stride + j] += w * q[r] * q[c];
  }
}

// out = M^32 seed / |M^32 seed| per joint, in the seed's hemisphere.
FG_SIMD_CLONES void dominant_vectors(const float* __restrict m, const float* seed, float* out,
                                     std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    float a[4][4];
    std::size_t e = 0;
    for (std::size_t r = 0; r < 4; ++r)
      for (std::size_t c = r; c < 4; ++c, ++e) a[r][c] = a[c][r] = m[e * stride + j];
    for (int s = 0; s < 5; ++s) {
      // M² over its trace (Σ λᵢ², the sum of M's squared entries): its
      // eigenvalues stay at most 1.
      const float trace =
          std::fabs(a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2] + a[3][3] * a[3][3] +
                    2.0f * (a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[0][3] * a[0][3] +
                            a[1][2] * a[1][2] + a[1][3] * a[1][3] + a[2][3] * a[2][3]));
      const float scale = trace > 1e-30f ? 1.0f / trace : 1.0f;
      float p[4][4];
      for (std::size_t r = 0; r < 4; ++r)
        for (std::size_t c = 0; c < 4; ++c)
          p[r][c] = scale *
                    (a[r][0] * a[0][c] + a[r][1] * a[1][c] + a[r][2] * a[2][c] + a[r][3] * a[3][c]);
      for (std::size_t r = 0; r < 4; ++r)
        for (std::size_t c = 0; c < 4; ++c) a[r][c] = p[r][c];
    }
    float sv[4], v[4];
    for (std::size_t c = 0; c < 4; ++c) sv[c] = seed[c * stride + j];
    for (std::size_t r = 0; r < 4; ++r)
      v[r] = a[r][0] * sv[0] + a[r][1] * sv[1] + a[r][2] * sv[2] + a[r][3] * sv[3];
    float n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    // A seed orthogonal to the answer (or no samples): the seed itself.
    const bool keep = n2 > 1e-12f;
    for (std::size_t c = 0; c < 4; ++c) v[c] = keep ? v[c] : sv[c];
    n2 = keep ? n2 : v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    const float dot = v[0] * sv[0] + v[1] * sv[1] + v[2] * sv[2] + v[3] * sv[3];
    const float k = (dot < 0.0f ? -1.0f : 1.0f) / std::sqrt(n2 > 0.0f ? n2 : 1.0f);
    for (std::size_t c = 0; c < 4; ++c) out[c * stride + j] = v[c] * k;
  }
}

float average_members(const Asset& asset, const std::int32_t* members, const float* weights,
                      std::size_t count, float t, int ref_last, const float* seed, float* out,
                      float* moments, std::int32_t* frames, float* fractions) {
  const auto stride = static_cast<std::size_t>(asset.joint_stride());
  const std::size_t frame_floats = 4 * stride;
  std::fill(moments, moments + 10 * stride, 0.0f);
  float h = 0.0f;
  for (std::size_t k = 0; k < count; ++k) {
    locate(asset, members[k], t, ref_last, frames[k], fractions[k]);
    const RootSample& p = asset.roots()[static_cast<std::size_t>(frames[k])];
    const RootSample& q = asset.roots()[static_cast<std::size_t>(frames[k]) + 1];
    h += weights[k] * (p.height + fractions[k] * (q.height - p.height));
    const float* a = asset.rotations().data() + static_cast<std::size_t>(frames[k]) * frame_floats;
    accumulate_moments(a, a + frame_floats, fractions[k], weights[k], moments, stride);
  }
  dominant_vectors(moments, seed, out, stride);
  return h;
}

void heaviest_member_pose(const Asset& asset, const std::int32_t* members, const float* weights,
                          std::size_t count, float t, int ref_last, float* out, float* accumulator,
                          std::int32_t* frames, float* fractions) {
  std::size_t heaviest = 0;
  for (std::size_t k = 1; k < count; ++k)
    if (weights[k] > weights[heaviest]) heaviest = k;
  std::int32_t frame = 0;
  float fraction = 0.0f;
  locate(asset, members[heaviest], t, ref_last, frame, fraction);
  // One member at weight 1, seeded with its own frame, is itself: the lerp
  // towards its next frame, normalised.
  const float one = 1.0f;
  blend_members(asset, members + heaviest, &one, 1, t, ref_last, asset.frame_rotations(frame), out,
                accumulator, frames, fractions, 1);
}

}  // namespace fg::rt::detail
