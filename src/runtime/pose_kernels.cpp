#include "pose_kernels.h"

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

}  // namespace fg::rt::detail
