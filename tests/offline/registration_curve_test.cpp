// The fitted time maps the compiler stores: monotone, slope-limited, close
// to the DTW path, and the identity for the reference itself.
#include "fatgraph/offline/registration_curve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fg {
namespace {

// A staircase like a DTW path's: the member wobbles around the straight
// line (1.5 frames either way, a period of 7 reference frames), so the path
// is runs of steps in one direction, held and caught up.
TimeMap staircase(int n, int m) {
  std::vector<std::pair<int, int>> path{{0, 0}};
  int j = 0;
  for (int i = 1; i < n; ++i) {
    const double line = (m - 1.0) * i / (n - 1.0) + 1.5 * std::sin(0.9 * i);
    const int want = i == n - 1 ? m - 1 : std::clamp(static_cast<int>(std::lround(line)), j, m - 1);
    // Catch up along the column first, then step diagonally into the row.
    while (j + 1 < want) path.emplace_back(i - 1, ++j);
    if (want > j) ++j;
    path.emplace_back(i, j);
  }
  return time_map_from_path(path);
}

void expect_sound(const std::vector<float>& f, int n, int m, double limit) {
  ASSERT_EQ(f.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(f.front(), 0.0f);
  EXPECT_EQ(f.back(), static_cast<float>(m - 1));
  const double mean = (m - 1.0) / (n - 1.0);
  for (int r = 0; r + 1 < n; ++r) {
    const double s = f[static_cast<std::size_t>(r + 1)] - f[static_cast<std::size_t>(r)];
    EXPECT_GE(s, mean / limit * (1 - 1e-4)) << "slope at " << r;
    EXPECT_LE(s, mean * limit * (1 + 1e-4)) << "slope at " << r;
  }
}

TEST(RegistrationCurve, TheReferenceOwnMapStaysTheIdentity) {
  const int n = 37;
  const TimeMap identity{{0.0, n - 1.0}, {0.0, n - 1.0}};
  const std::vector<float> f = fit_registration_curve(identity, n, n, 1.0, 30.0);
  for (int r = 0; r < n; ++r) EXPECT_NEAR(f[static_cast<std::size_t>(r)], r, 1e-5);
}

TEST(RegistrationCurve, AStaircaseBecomesSmoothWithinTheSlopeLimitAndNearThePath) {
  for (const auto& [n, m] : {std::pair{40, 40}, std::pair{40, 28}, std::pair{30, 55}}) {
    const TimeMap raw = staircase(n, m);
    // The raw map's slopes jump.
    double raw_min = 1e9, raw_max = 0.0;
    for (int r = 0; r + 1 < n; ++r) {
      raw_min = std::min(raw_min, raw.derivative(r + 0.5));
      raw_max = std::max(raw_max, raw.derivative(r + 0.5));
    }
    EXPECT_GE(raw_max / raw_min, 3.0);  // the staircase: held, then caught up
    const std::vector<float> f = fit_registration_curve(raw, n, m, 1.0, 30.0);
    expect_sound(f, n, m, 2.0);
    // The fit follows the path: nowhere more than the wobble (and the
    // staircase's runs) away, and about a frame on average.
    double sum = 0.0;
    for (int r = 0; r < n; ++r) {
      const double off = std::fabs(f[static_cast<std::size_t>(r)] - raw(r));
      EXPECT_LT(off, 2.5) << n << "x" << m << " at " << r;
      sum += off;
    }
    EXPECT_LT(sum / n, 1.2) << n << "x" << m;
  }
}

TEST(RegistrationCurve, ALongPauseIsSpreadUpToTheLimitNotPlayedAtOnce) {
  // The member waits for the first half of the reference, then moves at
  // twice its mean rate: the slope limit caps both pieces.
  const int n = 61, m = 31;
  const TimeMap raw{{0.0, 30.0, 60.0}, {0.0, 0.001, 30.0}};
  const std::vector<float> f = fit_registration_curve(raw, n, m, 1.0, 30.0, {0.1, 1.5});
  expect_sound(f, n, m, 1.5);
  // Still later than the straight line at the middle: the pause is kept as
  // far as the limit allows.
  EXPECT_LT(f[30], 15.0f);
}

TEST(RegistrationCurve, ResamplesToTheAssetRate) {
  // The DTW map is at the project's rate (30 fps); the asset at 60 has
  // twice the frames, and the map scales with them.
  const TimeMap raw{{0.0, 20.0}, {0.0, 10.0}};
  const std::vector<float> f = fit_registration_curve(raw, 41, 21, 2.0, 60.0);
  expect_sound(f, 41, 21, 2.0);
  EXPECT_NEAR(f[20], 10.0, 1e-4);
}

}  // namespace
}  // namespace fg
