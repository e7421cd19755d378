// DTW: the segment distance of Eq. (1) made symmetric, its path and time map.
#include "fatgraph/offline/dtw.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fatgraph/io/import.h"
#include "fatgraph/io/resample.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

DtwOptions banded(int band, bool path = true) {
  DtwOptions o;
  o.band = band;
  o.want_path = path;
  return o;
}

// |a_i − b_j| for two 1-D "motions": a toy distance with a known warp.
std::vector<float> toy(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<float> d;
  for (double x : a)
    for (double y : b) d.push_back(static_cast<float>(std::abs(x - y)));
  return d;
}

TEST(Dtw, IdenticalSegmentsHaveZeroDistanceAndTheDiagonalPath) {
  const std::vector<double> a{0, 1, 3, 4, 4.5, 7};
  auto r = dtw(toy(a, a), 6, 6);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->distance, 0.0);
  ASSERT_EQ(r->path.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(r->path[static_cast<std::size_t>(i)], std::pair(i, i));
  EXPECT_DOUBLE_EQ(r->map(2.5), 2.5);
  EXPECT_DOUBLE_EQ(r->map.derivative(2.5), 1.0);
}

TEST(Dtw, DiagonalPathGivesEquationOne) {
  // Equal lengths, a cost that makes the diagonal optimal: Σ d² / l.
  const std::vector<double> a{0, 1, 2, 3}, b{0.1, 1.2, 2.0, 3.3};
  auto r = dtw(toy(a, b), 4, 4);
  ASSERT_TRUE(r);
  const double eq1 = (0.01 + 0.04 + 0.0 + 0.09) / 4.0;
  EXPECT_NEAR(r->distance, eq1, 1e-6);
}

TEST(Dtw, SymmetricAndMonotone) {
  std::vector<double> a, b;
  for (int i = 0; i < 40; ++i) a.push_back(std::sin(0.2 * i));
  for (int j = 0; j < 55; ++j) b.push_back(1.1 * std::sin(0.2 * 40.0 / 55.0 * j + 0.1));
  auto ab = dtw(toy(a, b), 40, 55);
  auto ba = dtw(toy(b, a), 55, 40);
  ASSERT_TRUE(ab);
  ASSERT_TRUE(ba);
  EXPECT_NEAR(ab->distance, ba->distance, 1e-12);
  EXPECT_EQ(ab->path.front(), std::pair(0, 0));
  EXPECT_EQ(ab->path.back(), std::pair(39, 54));
  for (std::size_t k = 1; k < ab->path.size(); ++k) {
    const int di = ab->path[k].first - ab->path[k - 1].first,
              dj = ab->path[k].second - ab->path[k - 1].second;
    EXPECT_TRUE((di == 1 || di == 0) && (dj == 1 || dj == 0) && di + dj > 0);
  }
  // The map is strictly increasing from 0 to m − 1, its derivative positive,
  // and it follows the known stretch of 55 / 40.
  EXPECT_DOUBLE_EQ(ab->map(0), 0.0);
  EXPECT_DOUBLE_EQ(ab->map(39), 54.0);
  for (double t = 0; t < 39; t += 0.25) {
    EXPECT_LT(ab->map(t), ab->map(t + 0.25));
    EXPECT_GT(ab->map.derivative(t), 0.0);
    EXPECT_NEAR(ab->map(t), t * 54.0 / 39.0, 4.0);
  }
  EXPECT_NEAR(ab->map.inverse()(ab->map(17.3)), 17.3, 1e-9);
}

TEST(Dtw, BandAndPathlessRunsAgree) {
  std::vector<double> a, b;
  for (int i = 0; i < 60; ++i) a.push_back(std::cos(0.15 * i));
  for (int j = 0; j < 70; ++j) b.push_back(std::cos(0.15 * 60.0 / 70.0 * j));
  const auto d = toy(a, b);
  auto full = dtw(d, 60, 70);
  auto pathless = dtw(d, 60, 70, banded(0, false));
  auto wide = dtw(d, 60, 70, banded(8));
  auto narrow = dtw(d, 60, 70, banded(1));
  ASSERT_TRUE(full && pathless && wide && narrow);
  EXPECT_DOUBLE_EQ(full->distance, pathless->distance);
  EXPECT_TRUE(pathless->path.empty());
  EXPECT_NEAR(wide->distance, full->distance, 1e-9);  // the warp is near the diagonal
  EXPECT_GE(narrow->distance, full->distance);
  EXPECT_EQ(narrow->path.back(), std::pair(59, 69));
  EXPECT_FALSE(dtw(d, 60, 71));
  EXPECT_FALSE(dtw(d, 60, 70, banded(-1)));
}

TEST(Dtw, RealSegmentsAtTwoSpeeds) {
  FG_REQUIRE_MOCAP();
  // One walk at 30 fps, and the same walk read at 40 fps (played slower):
  // DTW finds the 4:3 stretch and a distance near 0; a different clip is
  // farther.
  const std::string path = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  auto slow = import_motion(path, test::import_at_fps(40.0));
  auto normal = import_motion(path, test::import_at_fps(30.0));
  ASSERT_TRUE(slow && normal);
  Motion a = slice_frames(normal->motion, 300, 345);  // 1.5 s
  Motion b = slice_frames(slow->motion, 400, 460);    // the same 1.5 s in 60 frames
  b.frame_time = a.frame_time;                        // one corpus rate: b now plays 4/3 slower
  Motion c = slice_frames(normal->motion, 700, 745);
  const std::vector<const Motion*> clips{&a, &b, &c};
  PoseFeatureOptions po;
  po.window = 1;
  auto pf = PoseFeatures::build(clips, po);
  ASSERT_TRUE(pf) << pf.error().to_string();
  auto ab = dtw(*pf, 0, 45, 45, 105);
  auto ba = dtw(*pf, 45, 105, 0, 45);
  auto in_band = dtw(*pf, 0, 45, 45, 105, banded(6, false));
  ASSERT_TRUE(ab && ba && in_band);
  EXPECT_NEAR(ab->distance, ba->distance, 1e-9);
  EXPECT_NEAR(in_band->distance, ab->distance, 1e-9);
  for (double t = 5; t < 40; t += 5) EXPECT_NEAR(ab->map(t), t * 4.0 / 3.0, 2.0) << t;
  auto ac = dtw(*pf, 0, 45, 105, 150);
  ASSERT_TRUE(ac);
  std::printf("walk vs itself slowed: %.3g, vs another part: %.3g (D²)\n", ab->distance,
              ac->distance);
  EXPECT_LT(ab->distance, 0.1 * ac->distance + 1e-6);
}

}  // namespace
}  // namespace fg
