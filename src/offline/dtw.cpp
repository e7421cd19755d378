#include "fatgraph/offline/dtw.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace fg {

double TimeMap::operator()(double t) const {
  if (a.empty()) return 0.0;
  if (a.size() == 1 || t <= a.front()) return b.front();
  if (t >= a.back()) return b.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(a.begin(), a.end(), t) - a.begin());
  const double u = (t - a[k - 1]) / (a[k] - a[k - 1]);
  return b[k - 1] + u * (b[k] - b[k - 1]);
}

double TimeMap::derivative(double t) const {
  if (a.size() < 2) return 0.0;
  auto k = static_cast<std::size_t>(std::upper_bound(a.begin(), a.end(), t) - a.begin());
  k = std::clamp<std::size_t>(k, 1, a.size() - 1);
  return (b[k] - b[k - 1]) / (a[k] - a[k - 1]);
}

TimeMap time_map_from_path(std::span<const std::pair<int, int>> path) {
  TimeMap map;
  if (path.empty()) return map;
  const auto [n1, m1] = path.back();  // n − 1, m − 1
  if (n1 == 0 || m1 == 0) {
    map.a = {0.0};
    map.b = {n1 == 0 ? m1 / 2.0 : 0.0};
    return map;
  }
  // Knots: the start, the centre of every run of equal steps, the end. A
  // run's centre lies strictly inside the path's corners, so the knots climb
  // in both coordinates except where runs are short; those are dropped.
  std::vector<std::pair<double, double>> knots{{0.0, 0.0}};
  std::size_t start = 0;  // first cell of the current run (the cell before its first step)
  auto step = [&](std::size_t k) {
    return std::pair{path[k].first - path[k - 1].first, path[k].second - path[k - 1].second};
  };
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (k + 1 < path.size() && step(k + 1) == step(k)) continue;
    double sa = 0.0, sb = 0.0;
    for (std::size_t q = start; q <= k; ++q) {
      sa += path[q].first;
      sb += path[q].second;
    }
    const auto cnt = static_cast<double>(k - start + 1);
    knots.emplace_back(sa / cnt, sb / cnt);
    start = k;
  }
  const std::pair<double, double> end{n1, m1};
  for (const auto& kn : knots) {
    if (!map.a.empty() && (kn.first <= map.a.back() || kn.second <= map.b.back())) continue;
    if (kn.first >= end.first || kn.second >= end.second) continue;
    map.a.push_back(kn.first);
    map.b.push_back(kn.second);
  }
  map.a.push_back(end.first);
  map.b.push_back(end.second);
  return map;
}

namespace {

// The band's columns [lo, hi] for every row, such that each row can be
// entered from the one before it (hi_i >= lo_{i+1} − 1).
void band_ranges(int n, int m, int band, std::vector<int>& lo, std::vector<int>& hi) {
  lo.assign(static_cast<std::size_t>(n), 0);
  hi.assign(static_cast<std::size_t>(n), m - 1);
  if (band <= 0) return;
  const double r = n > 1 ? static_cast<double>(m - 1) / (n - 1) : 0.0;
  for (int i = 0; i < n; ++i) {
    const double c = i * r;
    lo[static_cast<std::size_t>(i)] = std::clamp(static_cast<int>(std::floor(c)) - band, 0, m - 1);
    hi[static_cast<std::size_t>(i)] = std::clamp(static_cast<int>(std::ceil(c)) + band, 0, m - 1);
  }
  lo[0] = 0;
  hi[static_cast<std::size_t>(n - 1)] = m - 1;
  for (int i = n - 2; i >= 0; --i) {
    auto& h = hi[static_cast<std::size_t>(i)];
    h = std::max(h, lo[static_cast<std::size_t>(i + 1)] - 1);
  }
}

// The dynamic programme, fed one row of distances at a time.
class Dtw {
 public:
  Dtw(int n, int m, const DtwOptions& o)
      : n_(n), m_(m), want_path_(o.want_path), abandon_at_(o.abandon_at) {
    band_ranges(n, m, o.band, lo_, hi_);
    prev_.assign(static_cast<std::size_t>(m), kInf);
    cur_.assign(static_cast<std::size_t>(m), kInf);
    if (want_path_) {
      offset_.resize(static_cast<std::size_t>(n) + 1, 0);
      for (int i = 0; i < n; ++i)
        offset_[static_cast<std::size_t>(i) + 1] =
            offset_[static_cast<std::size_t>(i)] +
            static_cast<std::size_t>(hi_[static_cast<std::size_t>(i)] -
                                     lo_[static_cast<std::size_t>(i)] + 1);
      dir_.resize(offset_.back());
    }
  }
  bool abandoned() const { return abandoned_; }
  int lo(int i) const { return lo_[static_cast<std::size_t>(i)]; }
  int hi(int i) const { return hi_[static_cast<std::size_t>(i)]; }

  // Row i's distances D(i, j) for j in [lo(i), hi(i)], at d[j − lo(i)].
  void row(int i, const float* d) {
    const int l = lo(i), h = hi(i);
    const int pl = i > 0 ? lo(i - 1) : 0, ph = i > 0 ? hi(i - 1) : -1;
    // No reset of cur_: it is only read at columns this row wrote already,
    // and prev_ only inside the previous row's band.
    double row_min = kInf;
    for (int j = l; j <= h; ++j) {
      const double c = static_cast<double>(d[j - l]) * d[j - l];
      const auto J = static_cast<std::size_t>(j);
      double best = kInf;
      std::uint8_t dir = 0;  // 0 diagonal, 1 from (i − 1, j), 2 from (i, j − 1)
      if (i == 0 && j == 0) {
        best = 2.0 * c;
      } else {
        if (i > 0 && j > 0 && j - 1 >= pl && j - 1 <= ph) best = prev_[J - 1] + 2.0 * c;
        if (i > 0 && j >= pl && j <= ph && prev_[J] + c < best) {
          best = prev_[J] + c;
          dir = 1;
        }
        if (j > l && cur_[J - 1] + c < best) {
          best = cur_[J - 1] + c;
          dir = 2;
        }
      }
      cur_[J] = best;
      row_min = std::min(row_min, best);
      if (want_path_)
        dir_[offset_[static_cast<std::size_t>(i)] + static_cast<std::size_t>(j - l)] = dir;
    }
    std::swap(prev_, cur_);
    // Division rounds monotonically, so this is exact against the final
    // cost over n + m.
    if (row_min / (n_ + m_) >= abandon_at_) abandoned_ = true;
  }

  DtwResult finish() {
    DtwResult r;
    if (abandoned_) {
      r.distance = kInf;
      r.abandoned = true;
      return r;
    }
    r.distance = prev_[static_cast<std::size_t>(m_ - 1)] / (n_ + m_);
    if (!want_path_) return r;
    int i = n_ - 1, j = m_ - 1;
    r.path.emplace_back(i, j);
    while (i > 0 || j > 0) {
      const std::uint8_t d =
          dir_[offset_[static_cast<std::size_t>(i)] + static_cast<std::size_t>(j - lo(i))];
      if (d == 0) {
        --i;
        --j;
      } else if (d == 1) {
        --i;
      } else {
        --j;
      }
      r.path.emplace_back(i, j);
    }
    std::reverse(r.path.begin(), r.path.end());
    r.map = time_map_from_path(r.path);
    return r;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  int n_, m_;
  bool want_path_;
  double abandon_at_;
  bool abandoned_ = false;
  std::vector<int> lo_, hi_;
  std::vector<double> prev_, cur_;
  std::vector<std::size_t> offset_;
  std::vector<std::uint8_t> dir_;
};

}  // namespace

Result<DtwResult> dtw(std::span<const float> distances, int n, int m, const DtwOptions& options) {
  if (n < 1 || m < 1) return Error{"dtw", 0, "segments need at least one frame each"};
  if (options.band < 0) return Error{"dtw", 0, "band must be >= 0"};
  if (distances.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(m))
    return Error{"dtw", 0, "expected an n × m matrix of distances"};
  Dtw d(n, m, options);
  for (int i = 0; i < n && !d.abandoned(); ++i)
    d.row(i,
          distances.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(m) + d.lo(i));
  return d.finish();
}

Result<DtwResult> dtw(const PoseFeatures& features, int a_first, int a_end, int b_first, int b_end,
                      const DtwOptions& options) {
  const int n = a_end - a_first, m = b_end - b_first;
  if (n < 1 || m < 1) return Error{"dtw", 0, "segments need at least one frame each"};
  if (a_first < 0 || b_first < 0 || a_end > features.frame_count() ||
      b_end > features.frame_count())
    return Error{"dtw", 0, "segment outside the corpus"};
  if (options.band < 0) return Error{"dtw", 0, "band must be >= 0"};
  Dtw d(n, m, options);
  const int rows = std::max(1, options.run.block_rows);
  for (int r0 = 0; r0 < n && !d.abandoned(); r0 += rows) {
    const int r1 = std::min(n, r0 + rows);
    // Only the columns the band visits in these rows.
    int c0 = m, c1 = 0;
    for (int i = r0; i < r1; ++i) {
      c0 = std::min(c0, d.lo(i));
      c1 = std::max(c1, d.hi(i) + 1);
    }
    DistanceRunOptions run = options.run;
    run.block_rows = r1 - r0;
    run.progress = {};
    auto status = for_each_distance_block(
        features, DistanceRegion{a_first + r0, a_first + r1, b_first + c0, b_first + c1},
        [&](const DistanceBlock& b) {
          for (int r = 0; r < b.row_count && !d.abandoned(); ++r) {
            const int i = r0 + r;
            d.row(i, b.values + static_cast<std::size_t>(r) * b.stride +
                         static_cast<std::size_t>(d.lo(i) - c0));
          }
        },
        run);
    if (!status) return status.error();
  }
  return d.finish();
}

}  // namespace fg
