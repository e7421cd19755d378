#include "fatgraph/core/forward_kinematics.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "fatgraph/io/bvh_reader.h"

namespace fg {
namespace {

// A skeleton whose joint positions were worked out by hand. Every joint uses a
// different channel order and two non-zero 90-degree angles, so that any
// mistake in the order of the rotations moves a joint (see the derivations
// in the comments: Rz90 maps x->y, Rx90 maps y->z, Ry90 maps z->x).
constexpr const char* kHandBvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT A
  {
    OFFSET 0 1 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    JOINT B
    {
      OFFSET 1 0 0
      CHANNELS 3 Yrotation Zrotation Xrotation
      End Site
      {
        OFFSET 0 0 2
      }
    }
  }
  JOINT C
  {
    OFFSET 0 -1 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
  JOINT D
  {
    OFFSET 2 0 0
    CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
    JOINT E
    {
      OFFSET 0 1 0
      CHANNELS 3 Xrotation Zrotation Yrotation
      End Site
      {
        OFFSET 0 0 1
      }
    }
  }
  JOINT G
  {
    OFFSET 0 0 -1
    CHANNELS 3 Zrotation Xrotation Yrotation
  }
}
MOTION
Frames: 1
Frame Time: 0.0333333
1 2 3 90 90 0  90 90 0  90 90 0  90 90 0  0 0 1 90 90 0  90 90 0  0 0 0
)";

void expect_point(Vec3 got, Vec3 want, const char* what) {
  EXPECT_NEAR(got.x, want.x, 1e-5f) << what;
  EXPECT_NEAR(got.y, want.y, 1e-5f) << what;
  EXPECT_NEAR(got.z, want.z, 1e-5f) << what;
}

TEST(ForwardKinematics, HandComputedBvh) {
  auto m = parse_bvh(kHandBvh, "hand.bvh");
  ASSERT_TRUE(m) << m.error().to_string();
  ASSERT_EQ(m->joint_count(), 7);
  std::vector<Transform> g(7);
  forward_kinematics(*m, 0, g);
  // Root R = Rz90 Rx90 at (1,2,3).
  expect_point(g[0].translation, {1, 2, 3}, "Hips");
  // A = root + R (0,1,0): Rx90 -> (0,0,1), Rz90 keeps it.
  expect_point(g[1].translation, {1, 2, 4}, "A");
  // B = A + R Rx90 Ry90 (1,0,0) = A + R (0,1,0) = A + (0,0,1).
  expect_point(g[2].translation, {1, 2, 5}, "B");
  // C = root + R (0,-1,0) = root + (0,0,-1).
  expect_point(g[3].translation, {1, 2, 2}, "C");
  // D: position channels replace the offset: root + R (0,0,1) = root + (1,0,0).
  expect_point(g[4].translation, {2, 2, 3}, "D");
  // E = D + R Ry90 Rx90 (0,1,0) = D + R (1,0,0) = D + (0,1,0).
  expect_point(g[5].translation, {2, 3, 3}, "E");
  // G: a bare leaf without an End Site: root + R (0,0,-1) = root + (-1,0,0).
  expect_point(g[6].translation, {0, 2, 3}, "G");

  ASSERT_EQ(m->skeleton.end_sites.size(), 3u);
  std::vector<Vec3> ends(3);
  end_site_positions(m->skeleton, g, ends);
  // B's end: R Rx90 Ry90 Ry90 Rz90 (0,0,2) = (0,0,2) -> (1,2,7).
  expect_point(ends[0], {1, 2, 7}, "B end");
  // C's end: R Rz90 Ry90 (1,0,0) = R (0,0,-1) = (-1,0,0) -> (0,2,2).
  expect_point(ends[1], {0, 2, 2}, "C end");
  // E's end: R Ry90 Rx90 Rx90 Rz90 (0,0,1) = (0,-1,0) -> (2,2,3).
  expect_point(ends[2], {2, 2, 3}, "E end");
}

// Independent forward kinematics with 4x4-style matrix arithmetic in double,
// driven by the same channel values: random angles in every channel order.
TEST(ForwardKinematics, MatchesIndependentMatrixFk) {
  const char* orders[6] = {"Xrotation Yrotation Zrotation", "Xrotation Zrotation Yrotation",
                           "Yrotation Xrotation Zrotation", "Yrotation Zrotation Xrotation",
                           "Zrotation Xrotation Yrotation", "Zrotation Yrotation Xrotation"};
  const int axes[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-170.0, 170.0), off(-0.5, 0.5);
  const int n = 12;
  std::vector<std::array<double, 3>> offsets(n);
  std::ostringstream text;
  text.precision(17);
  text << "HIERARCHY\nROOT J0\n{\n";
  for (int j = 0; j < n; ++j) {
    offsets[j] = {off(rng), off(rng) + 0.3, off(rng)};
    if (j > 0) text << "JOINT J" << j << "\n{\n";
    text << "OFFSET " << offsets[j][0] << " " << offsets[j][1] << " " << offsets[j][2] << "\n";
    text << "CHANNELS " << (j == 0 ? "6 Xposition Yposition Zposition " : "3 ") << orders[j % 6]
         << "\n";
  }
  text << "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int j = 0; j < n; ++j) text << "}\n";
  const int frames = 5;
  std::vector<std::vector<double>> values(frames);
  text << "MOTION\nFrames: " << frames << "\nFrame Time: 0.01\n";
  for (int f = 0; f < frames; ++f) {
    values[f] = {off(rng), off(rng), off(rng)};
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c) values[f].push_back(angle(rng));
    for (double v : values[f]) text << v << " ";
    text << "\n";
  }
  auto m = parse_bvh(text.str(), "random.bvh");
  ASSERT_TRUE(m) << m.error().to_string();

  using M3 = std::array<std::array<double, 3>, 3>;
  auto rot = [](int axis, double deg) {
    const double a = deg * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
    if (axis == 0) return M3{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    if (axis == 1) return M3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    return M3{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  };
  auto mul = [](const M3& a, const M3& b) {
    M3 r{};
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) r[i][j] += a[i][k] * b[k][j];
    return r;
  };
  std::vector<Transform> g(n);
  for (int f = 0; f < frames; ++f) {
    forward_kinematics(*m, f, g);
    M3 R{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    std::array<double, 3> p{values[f][0], values[f][1],
                            values[f][2]};  // root position replaces offset
    for (int j = 0; j < n; ++j) {
      if (j > 0)
        for (int i = 0; i < 3; ++i)
          p[i] += R[i][0] * offsets[j][0] + R[i][1] * offsets[j][1] + R[i][2] * offsets[j][2];
      const double* a = &values[f][3 + 3 * j];
      R = mul(R, mul(rot(axes[j % 6][0], a[0]),
                     mul(rot(axes[j % 6][1], a[1]), rot(axes[j % 6][2], a[2]))));
      EXPECT_NEAR(g[j].translation.x, p[0], 2e-5) << "joint " << j << " frame " << f;
      EXPECT_NEAR(g[j].translation.y, p[1], 2e-5) << "joint " << j << " frame " << f;
      EXPECT_NEAR(g[j].translation.z, p[2], 2e-5) << "joint " << j << " frame " << f;
    }
  }
}

TEST(ForwardKinematics, AllFramesMatchesPerFrame) {
  auto m = parse_bvh(kHandBvh, "hand.bvh");
  ASSERT_TRUE(m);
  std::vector<Vec3> all(static_cast<std::size_t>(m->frame_count * m->joint_count()));
  std::vector<Transform> scratch(static_cast<std::size_t>(m->joint_count()));
  global_positions(*m, all, scratch);
  expect_point(all[2], {1, 2, 5}, "B via global_positions");
}

}  // namespace
}  // namespace fg
