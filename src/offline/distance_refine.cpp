#include "distance_refine.h"

#include <algorithm>
#include <cmath>

namespace fg::detail {

namespace {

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

}  // namespace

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

void refine_row(const PoseFeatures& pf, int s, int first, float* o, int n, int self) {
  for (int j = next_below(o, 0, n); j < n; j = next_below(o, j + 1, n))
    if (j != self) o[j] = static_cast<float>(refined_distance(pf, s, first + j));
}

}  // namespace fg::detail
