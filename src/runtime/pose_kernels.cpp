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

// Where each member is sampled at reference frame t (frames, fractions),
// and the blended root height there.
float locate_members(const Asset& asset, const std::int32_t* members, const float* weights,
                     std::size_t count, float t, int ref_last, std::int32_t* frames,
                     float* fractions) {
  float h = 0.0f;
  for (std::size_t k = 0; k < count; ++k) {
    locate(asset, members[k], t, ref_last, frames[k], fractions[k]);
    const RootSample& p = asset.roots()[static_cast<std::size_t>(frames[k])];
    const RootSample& q = asset.roots()[static_cast<std::size_t>(frames[k]) + 1];
    h += weights[k] * (p.height + fractions[k] * (q.height - p.height));
  }
  return h;
}

float blend_members(const Asset& asset, const std::int32_t* members, const float* weights,
                    std::size_t count, float t, int ref_last, const float* start, float* out,
                    float* accumulator, std::int32_t* frames, float* fractions, int iterations) {
  const auto stride = static_cast<std::size_t>(asset.joint_stride());
  const float h = locate_members(asset, members, weights, count, t, ref_last, frames, fractions);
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
    const float qw = a[j] + u * (b[j] - a[j]);
    const float qx = a[stride + j] + u * (b[stride + j] - a[stride + j]);
    const float qy = a[2 * stride + j] + u * (b[2 * stride + j] - a[2 * stride + j]);
    const float qz = a[3 * stride + j] + u * (b[3 * stride + j] - a[3 * stride + j]);
    const float ww = w * qw, wx = w * qx, wy = w * qy;
    m[j] += ww * qw;
    m[stride + j] += ww * qx;
    m[2 * stride + j] += ww * qy;
    m[3 * stride + j] += ww * qz;
    m[4 * stride + j] += wx * qx;
    m[5 * stride + j] += wx * qy;
    m[6 * stride + j] += wx * qz;
    m[7 * stride + j] += wy * qy;
    m[8 * stride + j] += wy * qz;
    m[9 * stride + j] += w * qz * qz;
  }
}

// out = M^32 seed / |M^32 seed| per joint, in the seed's hemisphere. M is
// symmetric: its 10 distinct entries (row-major upper triangle) are squared
// in registers, each joint one lane, so the loop vectorises across joints.
FG_SIMD_CLONES void dominant_vectors(const float* __restrict m, const float* seed, float* out,
                                     std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    float m00 = m[j], m01 = m[stride + j], m02 = m[2 * stride + j], m03 = m[3 * stride + j],
          m11 = m[4 * stride + j], m12 = m[5 * stride + j], m13 = m[6 * stride + j],
          m22 = m[7 * stride + j], m23 = m[8 * stride + j], m33 = m[9 * stride + j];
    for (int s = 0; s < 5; ++s) {
      const float p00 = m00 * m00 + m01 * m01 + m02 * m02 + m03 * m03;
      const float p01 = m00 * m01 + m01 * m11 + m02 * m12 + m03 * m13;
      const float p02 = m00 * m02 + m01 * m12 + m02 * m22 + m03 * m23;
      const float p03 = m00 * m03 + m01 * m13 + m02 * m23 + m03 * m33;
      const float p11 = m01 * m01 + m11 * m11 + m12 * m12 + m13 * m13;
      const float p12 = m01 * m02 + m11 * m12 + m12 * m22 + m13 * m23;
      const float p13 = m01 * m03 + m11 * m13 + m12 * m23 + m13 * m33;
      const float p22 = m02 * m02 + m12 * m12 + m22 * m22 + m23 * m23;
      const float p23 = m02 * m03 + m12 * m13 + m22 * m23 + m23 * m33;
      const float p33 = m03 * m03 + m13 * m13 + m23 * m23 + m33 * m33;
      // M² over its trace (Σ λᵢ²): its eigenvalues stay at most 1.
      const float trace = p00 + p11 + p22 + p33;
      const float k = trace > 1e-30f ? 1.0f / trace : 1.0f;
      m00 = p00 * k, m01 = p01 * k, m02 = p02 * k, m03 = p03 * k, m11 = p11 * k;
      m12 = p12 * k, m13 = p13 * k, m22 = p22 * k, m23 = p23 * k, m33 = p33 * k;
    }
    const float sw = seed[j], sx = seed[stride + j], sy = seed[2 * stride + j],
                sz = seed[3 * stride + j];
    float vw = m00 * sw + m01 * sx + m02 * sy + m03 * sz;
    float vx = m01 * sw + m11 * sx + m12 * sy + m13 * sz;
    float vy = m02 * sw + m12 * sx + m22 * sy + m23 * sz;
    float vz = m03 * sw + m13 * sx + m23 * sy + m33 * sz;
    const float n2 = vw * vw + vx * vx + vy * vy + vz * vz;
    // A seed orthogonal to the answer (or no samples): the seed itself.
    const bool keep = n2 > 1e-12f;
    vw = keep ? vw : sw;
    vx = keep ? vx : sx;
    vy = keep ? vy : sy;
    vz = keep ? vz : sz;
    const float len2 = vw * vw + vx * vx + vy * vy + vz * vz;
    const float dot = vw * sw + vx * sx + vy * sy + vz * sz;
    const float k = (dot < 0.0f ? -1.0f : 1.0f) / std::sqrt(len2 > 0.0f ? len2 : 1.0f);
    out[j] = vw * k;
    out[stride + j] = vx * k;
    out[2 * stride + j] = vy * k;
    out[3 * stride + j] = vz * k;
  }
}

float average_members(const Asset& asset, const std::int32_t* members, const float* weights,
                      std::size_t count, float t, int ref_last, const float* seed, float* out,
                      float* moments, std::int32_t* frames, float* fractions) {
  const auto stride = static_cast<std::size_t>(asset.joint_stride());
  const std::size_t frame_floats = 4 * stride;
  std::fill(moments, moments + 10 * stride, 0.0f);
  const float h = locate_members(asset, members, weights, count, t, ref_last, frames, fractions);
  for (std::size_t k = 0; k < count; ++k) {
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
