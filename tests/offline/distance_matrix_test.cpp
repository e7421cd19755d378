// The fast distance matrix against the per-pair double-precision reference
// on real clips of several skeletons, its invariances, and the closed form
// against an explicit alignment.
#include "fatgraph/offline/distance_matrix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <thread>
#include <tuple>

#include "distance_reference.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/heatmap.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "pair_products.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

PoseFeatureOptions with_window(int window) {
  PoseFeatureOptions o;
  o.window = window;
  return o;
}

DistanceRunOptions blocks_of(int rows) {
  DistanceRunOptions o;
  o.block_rows = rows;
  o.threads = 2;
  return o;
}

Motion load_clip(const std::string& rel, int first, int last) {
  auto m = import_motion(test::mocap_dir() + "/" + rel, test::import_at_fps(30.0));
  EXPECT_TRUE(m) << m.error().to_string();
  if (!m) return {};
  last = std::min(last, m->motion.frame_count);
  return slice_frames(m->motion, first, last);
}

PoseFeatures build(std::vector<const Motion*> clips, PoseFeatureOptions o = {}) {
  auto pf = PoseFeatures::build(clips, o);
  EXPECT_TRUE(pf) << pf.error().to_string();
  return std::move(pf).value();
}

// The largest |fast − reference| / max(1, reference) over all pairs near the
// diagonal, the clip edges and a random sample of the rest.
double worst_relative_error(const PoseFeatures& pf, const std::vector<float>& d) {
  const int n = pf.frame_count();
  double worst = 0.0;
  auto check = [&](int i, int j) {
    const double ref = reference_distance(pf, i, j);
    const double fast =
        d[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
    worst = std::max(worst, std::abs(fast - ref) / std::max(1.0, ref));
  };
  for (int i = 0; i < n; ++i)
    for (int k = -12; k <= 12; ++k)
      if (i + k >= 0 && i + k < n) check(i, i + k);
  for (int c = 0; c <= pf.clip_count(); ++c)
    for (int i = std::max(0, pf.clip_first(c) - 8); i < std::min(n, pf.clip_first(c) + 8); ++i)
      for (int j = 0; j < n; j += 7) check(i, j);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int s = 0; s < 20000; ++s) check(pick(rng), pick(rng));
  return worst;
}

struct Case {
  const char* name;
  const char* a;
  const char* b;
  int b_first;  // where the part of b starts (HDM05 clips are short)
};

class Agreement : public ::testing::TestWithParam<Case> {};

TEST_P(Agreement, FastMatchesReferenceOnRealClips) {
  FG_REQUIRE_MOCAP();
  const Case& c = GetParam();
  // Two clips (or two parts of one) of one skeleton: pairs within and across clips.
  const Motion a = load_clip(c.a, 0, 260);
  const Motion b = load_clip(c.b, c.b_first, c.b_first + 260);
  const PoseFeatures pf = build({&a, &b});
  auto d = distance_matrix(pf);
  ASSERT_TRUE(d);
  const double worst = worst_relative_error(pf, *d);
  RecordProperty("worst_error", std::to_string(worst));
  std::printf("[ %s ] %d frames, %d joints used: worst |fast - ref| / max(1, ref) = %.3g\n", c.name,
              pf.frame_count(), pf.used_joint_count(), worst);
  EXPECT_LT(worst, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(
    Skeletons, Agreement,
    ::testing::Values(Case{"cmu_cgspeed_bvh", "walk/cmu_cgspeed/144_03.bvh",
                           "kicks/cmu_cgspeed/144_05.bvh", 40},
                      Case{"snu_retarget_bvh", "walk/cmu69_snu_retarget/69_06_1.bvh",
                           "walk/cmu69_snu_retarget/69_07_1.bvh", 40},
                      Case{"snu_tennis_bvh", "batting/snu_tennis/tennis_KangTennisF15.bvh",
                           "batting/snu_tennis/tennis_KangTennisN00.bvh", 40},
                      Case{"hdm05_amc", "sneak/hdm05/HDM_bd_sneak2StepsLStart_002_120.amc",
                           "kicks/hdm05/HDM_bd_kickLFront1Reps_002_120.amc", 0}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// A clip turned about the vertical and moved on the floor: every distance to
// the copy equals the distance to the original; a window to itself is 0.
Motion turned_and_moved(const Motion& m, float angle, Vec3 shift) {
  Motion out = m;
  const Quat q = quat_from_axis_angle({0, 1, 0}, angle);
  for (int f = 0; f < out.frame_count; ++f) {
    out.frame_rotations(f)[0] = normalize(q * out.frame_rotations(f)[0]);
    out.frame_translations(f)[0] = rotate(q, out.frame_translations(f)[0]) + shift;
  }
  return out;
}

TEST(DistanceMatrix, InvariantToTurnsAndFloorMovesAndZeroOnItself) {
  FG_REQUIRE_MOCAP();
  const Motion a = load_clip("walk/cmu69_snu_retarget/69_06_1.bvh", 100, 400);
  const Motion b = turned_and_moved(a, 2.1f, {3.5f, 0.0f, -7.25f});
  const PoseFeatures pf = build({&a, &b});
  auto d = distance_matrix(pf);
  ASSERT_TRUE(d);
  const int n = a.frame_count, nn = pf.frame_count();
  auto at = [&](int i, int j) {
    return (*d)[static_cast<std::size_t>(i) * static_cast<std::size_t>(nn) +
                static_cast<std::size_t>(j)];
  };
  double worst_moved = 0.0, worst_self = 0.0;
  for (int i = 0; i < n; ++i) {
    worst_self = std::max({worst_self, std::abs(double(at(i, i))), std::abs(double(at(i, n + i))),
                           std::abs(double(at(n + i, i)))});
    for (int j = 0; j < n; ++j)
      worst_moved = std::max(worst_moved, std::abs(double(at(i, n + j)) - at(i, j)));
  }
  std::printf("turned copy: worst |D(i, j') - D(i, j)| = %.3g, worst D(i, i') = %.3g\n",
              worst_moved, worst_self);
  EXPECT_LT(worst_moved, 1e-4);
  EXPECT_LT(worst_self, 1e-4);
  for (int i = 0; i < n; ++i) EXPECT_EQ(at(i, i), 0.0f) << i;
  // Symmetric.
  for (int i = 0; i < nn; i += 13)
    for (int j = 0; j < nn; j += 11) EXPECT_NEAR(at(i, j), at(j, i), 1e-5);
}

TEST(DistanceMatrix, ClosedFormIsTheOptimalAlignment) {
  FG_REQUIRE_MOCAP();
  const Motion a = load_clip("kicks/snu_martial_arts/s_018_1_1.bvh", 0, 200);
  const PoseFeatures pf = build({&a});
  auto explicit_sum = [&](int i, int j, double theta, double x0, double z0) {
    const int si = pf.window_start(i), sj = pf.window_start(j);
    const double c = std::cos(theta), s = std::sin(theta);
    double sum = 0.0;
    for (int k = 0; k < pf.window(); ++k)
      for (int q = 0; q < pf.joint_count(); ++q) {
        const double w = pf.joint_weights()[static_cast<std::size_t>(q)];
        const Vec3 p = pf.position(si + k, q), p2 = pf.position(sj + k, q);
        const double tx = c * p2.x + s * p2.z + x0, tz = -s * p2.x + c * p2.z + z0;
        sum +=
            w * ((p.x - tx) * (p.x - tx) + (p.y - p2.y) * (p.y - p2.y) + (p.z - tz) * (p.z - tz));
      }
    return sum;
  };
  for (auto [i, j] : {std::pair{10, 150}, {60, 61}, {0, 199}, {100, 30}}) {
    const WindowAlignment al = reference_alignment(pf, i, j);
    const double at_opt = explicit_sum(i, j, al.theta, al.x0, al.z0);
    EXPECT_NEAR(at_opt, al.min_sum, 1e-7 * std::max(1.0, at_opt));
    for (double dt : {-0.02, 0.02})
      EXPECT_GT(explicit_sum(i, j, al.theta + dt, al.x0, al.z0), at_opt);
    for (double dx : {-0.01, 0.01}) {
      EXPECT_GT(explicit_sum(i, j, al.theta, al.x0 + dx, al.z0), at_opt);
      EXPECT_GT(explicit_sum(i, j, al.theta, al.x0, al.z0 + dx), at_opt);
    }
  }
}

TEST(DistanceMatrix, WindowsStayInsideTheirClip) {
  FG_REQUIRE_MOCAP();
  const Motion a = load_clip("walk/cmu16_snu_retarget/16_21_1.bvh", 0, 50);
  const Motion b = load_clip("walk/cmu16_snu_retarget/16_24_1.bvh", 0, 40);
  const PoseFeatures pf = build({&a, &b}, with_window(10));
  EXPECT_EQ(pf.window_start(0), 0);
  EXPECT_EQ(pf.window_start(4), 0);
  EXPECT_EQ(pf.window_start(5), 1);
  EXPECT_EQ(pf.window_start(49), 40);
  EXPECT_EQ(pf.window_start(50), 50);
  EXPECT_EQ(pf.window_start(89), 80);
  auto d = distance_matrix(pf);
  ASSERT_TRUE(d);
  const auto n = static_cast<std::size_t>(pf.frame_count());
  // The first h frames and the last W − 1 − h frames share their rows.
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_EQ((*d)[0 * n + j], (*d)[4 * n + j]);
    EXPECT_EQ((*d)[45 * n + j], (*d)[49 * n + j]);
  }
  // A region equals the same part of the full matrix (up to the float
  // rounding of differently shaped products).
  std::vector<float> region;
  auto st = for_each_distance_block(
      pf, DistanceRegion{3, 71, 45, 88},
      [&](const DistanceBlock& blk) {
        for (int r = 0; r < blk.row_count; ++r)
          for (int c = 0; c < blk.col_count; ++c) region.push_back(blk.value(r, c));
      },
      blocks_of(5));
  ASSERT_TRUE(st);
  std::size_t k = 0;
  for (std::size_t i = 3; i < 71; ++i)
    for (std::size_t j = 45; j < 88; ++j) EXPECT_NEAR(region[k++], (*d)[i * n + j], 1e-5);
}

// Several column tiles (the engine's are 1024 frames), several row blocks of
// an odd height, a region off the diagonal whose edges fall on no tile
// boundary, three clips, more threads than cores: blocks arrive once each, in
// increasing row order, on the calling thread; values agree with the
// reference and do not depend on the thread count.
TEST(DistanceMatrix, LargeOffDiagonalRegionInOddBlocks) {
  FG_REQUIRE_MOCAP();
  const Motion a = load_clip("walk/cmu_cgspeed/144_03.bvh", 0, 1300);
  const Motion b = load_clip("kicks/cmu_cgspeed/144_05.bvh", 0, 900);
  const Motion c = load_clip("kicks/cmu_cgspeed/144_06.bvh", 0, 700);
  const PoseFeatures pf = build({&a, &b, &c});
  const int n = pf.frame_count();
  ASSERT_GT(n, 2200);
  const DistanceRegion region{211, n - 5, 37, n - 1};
  const int rows = region.row_end - region.row_first, cols = region.col_end - region.col_first;
  auto run = [&](int threads, std::vector<float>& out) {
    WorkerPool pool(threads);  // its own, so that 3 can exceed the cores
    DistanceRunOptions o;
    o.block_rows = 97;
    o.threads = threads;
    o.pool = &pool;
    out.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), -1.0f);
    int next_row = region.row_first;
    const auto caller = std::this_thread::get_id();
    auto st = for_each_distance_block(
        pf, region,
        [&](const DistanceBlock& blk) {
          EXPECT_EQ(std::this_thread::get_id(), caller);
          EXPECT_EQ(blk.first_row, next_row);
          EXPECT_EQ(blk.first_col, region.col_first);
          EXPECT_EQ(blk.col_count, cols);
          EXPECT_LE(blk.row_count, 97);
          next_row = blk.first_row + blk.row_count;
          for (int r = 0; r < blk.row_count; ++r)
            for (int k = 0; k < cols; ++k)
              out[static_cast<std::size_t>(blk.first_row - region.row_first + r) *
                      static_cast<std::size_t>(cols) +
                  static_cast<std::size_t>(k)] = blk.value(r, k);
        },
        o);
    ASSERT_TRUE(st);
    EXPECT_EQ(next_row, region.row_end);
  };
  std::vector<float> one, three;
  run(1, one);
  run(3, three);
  EXPECT_EQ(one, three);
  double worst = 0.0;
  auto check = [&](int i, int j) {
    const double ref = reference_distance(pf, i, j);
    const double fast =
        one[static_cast<std::size_t>(i - region.row_first) * static_cast<std::size_t>(cols) +
            static_cast<std::size_t>(j - region.col_first)];
    worst = std::max(worst, std::abs(fast - ref) / std::max(1.0, ref));
  };
  // Around the column tile edges and the block edges, then at random.
  for (int e = region.col_first; e < region.col_end; e += 1024)
    for (int j = std::max(region.col_first, e - 12); j < std::min(region.col_end, e + 12); ++j)
      for (int i = region.row_first; i < region.row_end; i += 13) check(i, j);
  for (int e = region.row_first; e < region.row_end; e += 97)
    for (int i = std::max(region.row_first, e - 2); i < std::min(region.row_end, e + 2); ++i)
      for (int j = region.col_first; j < region.col_end; j += 5) check(i, j);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick_row(region.row_first, region.row_end - 1);
  std::uniform_int_distribution<int> pick_col(region.col_first, region.col_end - 1);
  for (int s = 0; s < 20000; ++s) check(pick_row(rng), pick_col(rng));
  std::printf("%d frames, region %d x %d: worst |fast - ref| / max(1, ref) = %.3g\n", n, rows, cols,
              worst);
  EXPECT_LT(worst, 1e-4);
  // The diagonal inside the region is exactly 0.
  for (int i = std::max(region.row_first, region.col_first);
       i < std::min(region.row_end, region.col_end); ++i)
    EXPECT_EQ(one[static_cast<std::size_t>(i - region.row_first) * static_cast<std::size_t>(cols) +
                  static_cast<std::size_t>(i - region.col_first)],
              0.0f);
}

// The thread count changes who computes a tile, never its value: a real
// clip's whole matrix, bit for bit, on one thread, on two of a pool of the
// caller's (twice, the pool reused) and on the shared pool.
TEST(DistanceMatrix, BitIdenticalOnOneAndTwoThreads) {
  FG_REQUIRE_MOCAP();
  const Motion walk = load_clip("walk/cmu_cgspeed/144_03.bvh", 0, 1120);
  const PoseFeatures pf = build({&walk});
  ASSERT_GT(pf.frame_count(), 1000);
  auto matrix = [&](int threads, WorkerPool* pool) {
    DistanceRunOptions o;
    o.block_rows = 128;  // several blocks, so that both buffers are used
    o.threads = threads;
    o.pool = pool;
    auto d = distance_matrix(pf, o);
    EXPECT_TRUE(d) << d.error().to_string();
    return d ? std::move(*d) : std::vector<float>{};
  };
  const std::vector<float> one = matrix(1, nullptr);
  ASSERT_EQ(one.size(), static_cast<std::size_t>(pf.frame_count()) * pf.frame_count());
  WorkerPool two(2);
  for (const std::vector<float>& other : {matrix(0, &two), matrix(2, &two), matrix(0, nullptr)}) {
    ASSERT_EQ(other.size(), one.size());
    EXPECT_EQ(std::memcmp(other.data(), one.data(), one.size() * sizeof(float)), 0);
  }
}

// Every SIMD width of the pair-product kernel this CPU can run (AVX-512, AVX2,
// the portable 4-lane one) gives the reference's distances, on the
// synthetic walker (so this runs without ../shared) in several clips.
TEST(DistanceMatrix, EveryKernelWidthMatchesTheReference) {
  SyntheticWalkOptions o;
  o.fps = 30.0;
  o.seed = 11;
  o.steps = 80;
  auto walk = generate_synthetic_walk(o);
  ASSERT_TRUE(walk) << walk.error().to_string();
  ASSERT_GT(walk->motion.frame_count, 1000);
  // Long clips get column chunks of their own (direct writes, with the clip
  // ends' repeated windows filled in), the two short ones share a chunk
  // (staging rows).
  const Motion a = slice_frames(walk->motion, 0, 700);
  const Motion b = slice_frames(walk->motion, 700, 760);
  const Motion b2 = slice_frames(walk->motion, 760, 800);
  const Motion c = slice_frames(walk->motion, 800, walk->motion.frame_count);
  const PoseFeatures pf = build({&a, &b, &b2, &c});
  std::vector<float> first;
  for (int lanes : {16, 8, 4}) {
    detail::force_pair_product_lanes(lanes);
    const int used = detail::pair_product_lanes();
    if (used != lanes) continue;  // the CPU cannot run this width
    auto d = distance_matrix(pf, blocks_of(96));
    ASSERT_TRUE(d);
    const double worst = worst_relative_error(pf, *d);
    std::printf("[ %d lanes ] worst |fast - ref| / max(1, ref) = %.3g\n", lanes, worst);
    EXPECT_LT(worst, 1e-4) << lanes << " lanes";
    if (first.empty()) {
      first = *d;
      continue;
    }
    double diff = 0.0;
    for (std::size_t k = 0; k < first.size(); ++k)
      diff = std::max(diff, static_cast<double>(std::abs(first[k] - (*d)[k])));
    EXPECT_LT(diff, 1e-5) << lanes << " lanes against the widest";
  }
  detail::force_pair_product_lanes(0);
}

TEST(DistanceMatrix, RejectsWindowsLongerThanTheEngineSupports) {
  Motion m;
  m.skeleton.add_joint("root", -1, {0, 1, 0}, RotationOrder::kZYX, true);
  m.skeleton.add_joint("a", 0, {0, 0.5f, 0});
  m.resize(kMaxWindowFrames + 10);
  std::vector<const Motion*> clips{&m};
  EXPECT_TRUE(PoseFeatures::build(clips, with_window(kMaxWindowFrames)));
  auto pf = PoseFeatures::build(clips, with_window(kMaxWindowFrames + 1));
  ASSERT_FALSE(pf);
  EXPECT_NE(pf.error().message.find(std::to_string(kMaxWindowFrames)), std::string::npos)
      << pf.error().message;
}

TEST(DistanceMatrix, RejectsBadInput) {
  Motion m;
  m.skeleton.add_joint("root", -1, {0, 1, 0}, RotationOrder::kZYX, true);
  m.skeleton.add_joint("a", 0, {0, 0.5f, 0});
  m.resize(5);
  std::vector<const Motion*> clips{&m};
  EXPECT_FALSE(PoseFeatures::build(clips, with_window(6)));  // shorter than the window
  PoseFeatureOptions o = with_window(2);
  o.joint_weights = {0.0, 0.0};
  EXPECT_FALSE(PoseFeatures::build(clips, o));
  o.joint_weights = {1.0};
  EXPECT_FALSE(PoseFeatures::build(clips, o));
  EXPECT_FALSE(PoseFeatures::build(std::vector<const Motion*>{}));
  Motion other = m;
  other.skeleton.add_joint("b", 1, {0, 0.5f, 0});
  other.resize(5);
  EXPECT_FALSE(PoseFeatures::build(std::vector<const Motion*>{&m, &other}, with_window(2)));
  o = with_window(2);
  o.joint_weights.clear();
  o.height = 1.7;
  auto pf = PoseFeatures::build(clips, o);
  ASSERT_TRUE(pf);
  EXPECT_FALSE(
      for_each_distance_block(*pf, DistanceRegion{0, 6, 0, 5}, [](const DistanceBlock&) {}));
  // A window and a height, when given, are real values: 0 no longer means
  // "the default", and each refusal names its field.
  for (const auto& [window, height, field] :
       {std::tuple<std::optional<int>, std::optional<double>, const char*>{0, 1.7, "window"},
        {-3, 1.7, "window"},
        {kMaxWindowFrames + 1, 1.7, "window"},
        {2, 0.0, "height"},
        {2, std::nan(""), "height"},
        {2, 2e3, "height"}}) {
    PoseFeatureOptions bad;
    bad.window = window;
    bad.height = height;
    auto r = PoseFeatures::build(clips, bad);
    ASSERT_FALSE(r) << field;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument) << field;
    EXPECT_EQ(r.error().field, field);
  }
  // Unset: a third of a second (at 30 fps, 10 frames; this clip runs at the
  // Motion default) and the measured height.
  Motion longer = m;
  longer.resize(40);
  auto defaults = PoseFeatures::build(std::vector<const Motion*>{&longer});
  ASSERT_TRUE(defaults) << defaults.error().to_string();
  EXPECT_EQ(defaults->window(), std::max(1, static_cast<int>(std::lround(longer.fps() / 3.0))));
  EXPECT_GT(defaults->height(), 0.0);
}

TEST(DistanceMatrix, DefaultWeightsDropJointsOnTopOfTheirParent) {
  Skeleton s;
  s.add_joint("Hips", -1, {0, 0, 0}, RotationOrder::kZYX, true);
  s.add_joint("LHipJoint", 0, {0, 0, 0});
  s.add_joint("LeftUpLeg", 1, {0.1f, -0.1f, 0});
  const auto w = default_joint_weights(s);
  EXPECT_EQ(w, (std::vector<double>{1.0, 0.0, 1.0}));
}

TEST(DistanceImage, NanAndInfinityNeverReachAPixelIndex) {
  // Distances that overflowed (a degenerate metric) must draw, not crash.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float values[4] = {0.0f, nan, inf, 1.0f};
  DistanceBlock block;
  block.row_count = block.col_count = 2;
  block.values = values;
  block.stride = 2;
  DistanceImage image(2, 2);
  image.add(block);
  EXPECT_TRUE(std::isfinite(image.robust_max()));
  const std::string path = (std::filesystem::temp_directory_path() / "fg_nan_heatmap.png").string();
  EXPECT_TRUE(image.write_png(path));
  EXPECT_TRUE(image.write_png(path, std::nan("")));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fg
