#include "fatgraph/io/asf_amc_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "fatgraph/core/forward_kinematics.h"
#include "test_paths.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

// A small ASF covering the features the unit tests need. Bones are listed out
// of hierarchy order on purpose (b before a).
constexpr const char* kTinyAsf =
    "# comment\n"
    ":version 1.10\n"
    ":name TEST\n"
    ":units\n"
    "  mass 1.0\n"
    "  length 0.5\n"
    "  angle deg\n"
    ":documentation\n"
    "  free text: anything\n"
    ":root\n"
    "  order TX TY TZ RX RY RZ\n"
    "  axis XYZ\n"
    "  position 0 0 0\n"
    "  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n"
    "    id 2\n"
    "    name b\n"
    "    direction 1 0 0\n"
    "    length 2\n"
    "    axis 0 0 0 XYZ\n"
    "    dof rx rz\n"
    "    limits (-180 180)\n"
    "           (-inf inf)\n"
    "  end\n"
    "  begin\n"
    "    id 1\n"
    "    name a\n"
    "    direction 0 2 0\n"  // not unit: the reader normalizes
    "    length 3\n"
    "    axis 0 0 90 XYZ\n"
    "    dof rx\n"
    "  end\n"
    "  begin\n"
    "    id 3\n"
    "    name c\n"
    "    direction 0 0 1\n"
    "    length 1\n"
    "    axis 90 0 90 XYZ\n"
    "    dof rx\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root a c\n"
    "    a b\n"
    "  end\n";

constexpr float kPi = std::numbers::pi_v<float>;

Vec3 rotated(const Motion& m, int frame, int joint, Vec3 v) {
  return rotate(m.frame_rotations(frame)[static_cast<size_t>(joint)], v);
}

void expect_near(Vec3 a, Vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

Result<AsfAmcClip> tiny(const std::string& amc, const std::string& amc_name = "tiny.amc",
                        const AsfAmcReadOptions& options = {}) {
  return parse_asf_amc(kTinyAsf, "tiny.asf", amc, amc_name, options);
}

TEST(AsfAmcReader, BuildsSkeletonDepthFirst) {
  auto clip = tiny("1\nroot 0 0 0 0 0 0\n");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  const Skeleton& s = clip->motion.skeleton;
  ASSERT_EQ(s.joint_count(), 4);
  EXPECT_EQ(s.names, (std::vector<std::string>{"root", "a", "b", "c"}));
  EXPECT_EQ(s.parents, (std::vector<int>{-1, 0, 1, 0}));
  expect_near(s.offsets[1], {0, 0, 0}, 1e-6f, "a starts at the root");
  expect_near(s.offsets[2], {0, 3, 0}, 1e-6f, "b starts at a's end");
  ASSERT_EQ(s.end_sites.size(), 2u);
  EXPECT_EQ(s.end_sites[0].joint, 2);
  expect_near(s.end_sites[0].offset, {2, 0, 0}, 1e-6f, "b's end");
  EXPECT_EQ(s.end_sites[1].joint, 3);
  expect_near(s.end_sites[1].offset, {0, 0, 1}, 1e-6f, "c's end");
  EXPECT_EQ(s.has_position_channels, (std::vector<bool>{true, false, false, false}));
  EXPECT_NEAR(clip->length_unit_m, 0.0254 / 0.5, 1e-12);
  EXPECT_EQ(clip->motion.frame_count, 1);
  EXPECT_EQ(clip->motion.source, "tiny.amc");
}

TEST(AsfAmcReader, AxisFrameConjugatesDofRotation) {
  // a: C = Rz(90), so its rx turns about C's x axis, which is world +y.
  // c: axis 90 0 90 XYZ acts x first then z: C = Rz(90) * Rx(90) and C's x
  // axis is world +y as well (the opposite order would give +z).
  auto clip = tiny("1\na 90\nc 90\n");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  const Motion& m = clip->motion;
  for (int joint : {1, 3}) {
    const std::string name = m.skeleton.names[static_cast<size_t>(joint)];
    expect_near(rotated(m, 0, joint, {0, 1, 0}), {0, 1, 0}, 1e-5f, name + " keeps its axis");
    expect_near(rotated(m, 0, joint, {0, 0, 1}), {1, 0, 0}, 1e-5f, name + ": z -> x");
  }
}

TEST(AsfAmcReader, DofsActInListedOrder) {
  // b: dof "rx rz": rx acts first, M = Rz * Rx. (0,0,1) -Rx90-> (0,-1,0)
  // -Rz90-> (1,0,0); the other order would give (0,-1,0).
  auto clip = tiny("1\nb 90 90\n");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  expect_near(rotated(clip->motion, 0, 2, {0, 0, 1}), {1, 0, 0}, 1e-5f, "b");
}

TEST(AsfAmcReader, RootChannelsAndForwardKinematics) {
  // Root turned 90 degrees about y (the big angle wraps), moved to (1,2,3).
  auto clip = tiny(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 0 810 0\na 0\nb 0 0\nc 0\n");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  const Motion& m = clip->motion;
  expect_near(m.root_translation(0), {1, 2, 3}, 1e-6f, "root position");
  std::vector<Transform> g(static_cast<size_t>(m.joint_count()));
  forward_kinematics(m, 0, g);
  expect_near(g[2].translation, {1, 5, 3}, 1e-5f, "b start");
  std::vector<Vec3> ends(m.skeleton.end_sites.size());
  end_site_positions(m.skeleton, g, ends);
  expect_near(ends[0], {1, 5, 1}, 1e-5f, "b end: +x turned by Ry(90) is -z");
}

TEST(AsfAmcReader, RadiansAndMissingBonesKeepPreviousValues) {
  auto clip = tiny(":RADIANS\r\n1\r\nb 0 1.5707963\n2\nroot 0 0 0 0 0 0\r\n3\n");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  const Motion& m = clip->motion;
  ASSERT_EQ(m.frame_count, 3);
  for (int f = 0; f < 3; ++f)
    expect_near(rotated(m, f, 2, {1, 0, 0}), {0, 1, 0}, 1e-5f, "frame " + std::to_string(f));
  expect_near(rotated(m, 0, 1, {0, 0, 1}), {0, 0, 1}, 1e-6f, "a never given: identity");
}

TEST(AsfAmcReader, AsfAnglesInRadians) {
  std::string asf = kTinyAsf;
  asf.replace(asf.find("angle deg"), 9, "angle rad");
  asf.replace(asf.find("axis 0 0 90 XYZ"), 15, "axis 0 0 1.5707963 XYZ");
  auto clip = parse_asf_amc(asf, "rad.asf", "1\na 1.5707963\n", "rad.amc");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  expect_near(rotated(clip->motion, 0, 1, {0, 0, 1}), {1, 0, 0}, 1e-5f, "a");
}

TEST(AsfAmcReader, FrameRate) {
  auto named = tiny("1\n", "dir/HDM_xx_take_060.amc");
  ASSERT_TRUE(named.ok());
  EXPECT_NEAR(named->motion.fps(), 60.0, 1e-9);
  auto upper = tiny("1\n", "HDM_xx_take_30.AMC");
  ASSERT_TRUE(upper.ok());
  EXPECT_NEAR(upper->motion.fps(), 30.0, 1e-9);
  auto plain = tiny("1\n", "walk.amc");
  ASSERT_TRUE(plain.ok());
  EXPECT_NEAR(plain->motion.fps(), 120.0, 1e-9);
  AsfAmcReadOptions options;
  options.fps = 25.0;
  auto forced = tiny("1\n", "x_60.amc", options);
  ASSERT_TRUE(forced.ok());
  EXPECT_NEAR(forced->motion.fps(), 25.0, 1e-9);
  options.fps = -1.0;
  EXPECT_FALSE(tiny("1\n", "x.amc", options).ok());
}

TEST(AsfAmcReader, FrameNumbersMustBeConsecutive) {
  auto clip = tiny("#c\n:FULLY-SPECIFIED\n5\na 1\n6\na 2\n8\na 3\n");
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().file, "tiny.amc");
  EXPECT_EQ(clip.error().line, 7);
  EXPECT_NE(clip.error().message.find("expected 7"), std::string::npos) << clip.error().message;
}

TEST(AsfAmcReader, RejectsTooManyBones) {
  std::string asf = ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n:bonedata\n";
  for (int i = 0; i < 1100; ++i)
    asf += " begin\n  name b" + std::to_string(i) + "\n  direction 0 1 0\n  length 1\n end\n";
  auto clip = parse_asf_amc(asf, "big.asf", "1\n", "big.amc");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message.find("more than 1024 bones"), std::string::npos);
  EXPECT_EQ(clip.error().line, 4 + 1024 * 5 + 1);
}

TEST(AsfAmcReader, SparseFramesAreBoundedByFileSize) {
  // 200k empty frames of 201 joints would need 1.1 GB of poses from 1.3 MB
  // of text: refused before the poses are allocated.
  std::string amc;
  for (int i = 1; i <= 200000; ++i) amc += std::to_string(i) + "\n";
  std::string asf = ":root\n order TX TY TZ RX RY RZ\n:bonedata\n";
  for (int i = 0; i < 200; ++i)
    asf += " begin\n  name b" + std::to_string(i) + "\n  direction 0 1 0\n  length 1\n end\n";
  asf += ":hierarchy\n begin\n  root";
  for (int i = 0; i < 200; ++i) asf += " b" + std::to_string(i);
  asf += "\n end\n";
  auto clip = parse_asf_amc(asf, "wide.asf", amc, "wide.amc");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message.find("too many frames"), std::string::npos)
      << clip.error().message;
}

TEST(AsfAmcReader, ReportsMissingFiles) {
  auto clip = read_asf_amc("/nonexistent/x.asf", "/nonexistent/x.amc");
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().file, "/nonexistent/x.asf");
  auto no_asf = read_asf_amc("", "/nonexistent/x.amc");
  ASSERT_FALSE(no_asf.ok());
  EXPECT_EQ(no_asf.error().file, "/nonexistent/x.amc");
}

TEST(AsfAmcReader, FindsAsfForAmc) {
  const fs::path dir = fs::temp_directory_path() / ("fg_asf_find_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto touch = [&](const std::string& name) { std::ofstream(dir / name) << "x"; };
  const std::string amc = (dir / "HDM_bd_walk_001_120.amc").string();
  touch("HDM_bd_walk_001_120.amc");
  EXPECT_EQ(find_asf_for_amc(amc), "");
  touch("other.asf");
  EXPECT_EQ(find_asf_for_amc(amc), (dir / "other.asf").string()) << "the only one";
  touch("HDM_bd.asf");
  touch("HDM_bk.asf");
  touch("HDM.asf");
  EXPECT_EQ(find_asf_for_amc(amc), (dir / "HDM_bd.asf").string()) << "longest prefix";
  touch("HDM_bd.ASF");
  EXPECT_EQ(find_asf_for_amc(amc), "") << "two equally good";
  fs::remove(dir / "HDM_bd.ASF");
  fs::remove(dir / "HDM_bd.asf");
  fs::remove(dir / "HDM.asf");
  EXPECT_EQ(find_asf_for_amc(amc), "") << "no prefix and several";
  EXPECT_EQ(find_asf_for_amc((dir / "missing" / "x.amc").string()), "");
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------
// Malformed files. Each starts with "# expect: LINE TEXT": the error must name
// that file and line and its message must contain TEXT. The AMC ones are read
// against kTinyAsf.

TEST(AsfAmcReader, MalformedFiles) {
  const std::string dir = test::test_data_dir() + "/malformed";
  int checked = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool is_asf = name.rfind("asf_", 0) == 0;
    const bool is_amc = name.rfind("amc_", 0) == 0;
    if (!is_asf && !is_amc) continue;
    SCOPED_TRACE(name);
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::istringstream header(text.substr(0, text.find('\n')));
    std::string hash, tag, expected_text;
    int expected_line = 0;
    header >> hash >> tag >> expected_line;
    std::getline(header >> std::ws, expected_text);
    if (!expected_text.empty() && expected_text.back() == '\r') expected_text.pop_back();
    ASSERT_EQ(tag, "expect:") << "first line must be '# expect: LINE TEXT'";
    const std::string path = entry.path().string();
    auto clip = is_asf ? parse_asf_amc(text, path, "1\n", "ok.amc")
                       : parse_asf_amc(kTinyAsf, "tiny.asf", text, path);
    ASSERT_FALSE(clip.ok());
    const Error& e = clip.error();
    EXPECT_EQ(e.file, path);
    EXPECT_EQ(e.line, expected_line) << e.to_string();
    EXPECT_NE(e.message.find(expected_text), std::string::npos)
        << "'" << expected_text << "' not in: " << e.to_string();
    // Through the file API too (the AMC ones find no ASF next to them).
    if (is_asf) {
      auto from_file = read_asf_amc(path, path);
      ASSERT_FALSE(from_file.ok());
      EXPECT_EQ(from_file.error().line, expected_line);
    }
    ++checked;
  }
  EXPECT_GE(checked, 20) << "malformed files in " << dir;
}

TEST(AsfAmcReader, TruncatedInputNeverSucceedsSilently) {
  // Every prefix of a valid pair either parses or fails with a line inside
  // the text; none may crash (run under the sanitizers in CI).
  const std::string asf = kTinyAsf;
  const std::string amc = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 4 5 6\na 1\nb 2 3\nc 4\n";
  for (size_t n = 0; n < asf.size(); ++n) {
    auto clip = parse_asf_amc(asf.substr(0, n), "t.asf", amc, "t.amc");
    if (!clip.ok()) {
      EXPECT_GE(clip.error().line, 1);
      EXPECT_LE(clip.error().line, 80);
    }
  }
  for (size_t n = 0; n < amc.size(); ++n) {
    auto clip = parse_asf_amc(asf, "t.asf", amc.substr(0, n), "t.amc");
    if (!clip.ok()) {
      EXPECT_GE(clip.error().line, 1) << n;
    }
  }
}

// ---------------------------------------------------------------------------
// Real HDM05 data.

// Frame counts from mocap/SOURCES.md.
const std::map<std::string, int>& expected_frames() {
  static const std::map<std::string, int> frames = {
      {"HDM_bd_sneak2StepsLStart_001_120.amc", 232}, {"HDM_bd_sneak2StepsLStart_002_120.amc", 254},
      {"HDM_bd_sneak2StepsLStart_003_120.amc", 261}, {"HDM_bk_sneak2StepsLStart_004_120.amc", 308},
      {"HDM_bk_sneak2StepsLStart_005_120.amc", 297}, {"HDM_bk_sneak2StepsLStart_006_120.AMC", 290},
      {"HDM_dg_sneak2StepsLStart_007_120.amc", 258}, {"HDM_dg_sneak2StepsLStart_008_120.amc", 223},
      {"HDM_dg_sneak2StepsLStart_009_120.amc", 215}, {"HDM_dg_sneak2StepsLStart_010_120.amc", 228},
      {"HDM_bd_kickLFront1Reps_001_120.amc", 161},   {"HDM_bd_kickLFront1Reps_002_120.amc", 236},
      {"HDM_bd_kickLFront1Reps_003_120.amc", 151},   {"HDM_bd_kickLFront1Reps_004_120.amc", 214},
      {"HDM_bd_kickLFront1Reps_005_120.amc", 196},   {"HDM_bd_kickLFront1Reps_006_120.amc", 223},
      {"HDM_bk_kickLFront1Reps_007_120.amc", 293},   {"HDM_bk_kickLFront1Reps_008_120.amc", 220},
      {"HDM_bk_kickLFront1Reps_009_120.amc", 238},   {"HDM_bk_kickLFront1Reps_010_120.amc", 241},
      {"HDM_bk_kickLFront1Reps_011_120.amc", 167},   {"HDM_bk_kickLFront1Reps_012_120.amc", 204},
      {"HDM_dg_kickLFront1Reps_013_120.amc", 359},   {"HDM_dg_kickLFront1Reps_014_120.amc", 216},
      {"HDM_dg_kickLFront1Reps_015_120.amc", 197},   {"HDM_dg_kickLFront1Reps_016_120.amc", 238},
      {"HDM_dg_kickLFront1Reps_017_120.amc", 129},   {"HDM_dg_kickLFront1Reps_018_120.amc", 221},
  };
  return frames;
}

int joint(const Skeleton& s, const std::string& name) {
  const auto it = std::find(s.names.begin(), s.names.end(), name);
  return it == s.names.end() ? -1 : static_cast<int>(it - s.names.begin());
}

TEST(AsfAmcReaderData, EveryHdm05ClipLoads) {
  FG_REQUIRE_MOCAP();
  int loaded = 0;
  for (const char* folder : {"sneak/hdm05", "kicks/hdm05"}) {
    for (const std::string& amc :
         test::files_with_extension(test::mocap_dir() + "/" + folder, ".amc")) {
      SCOPED_TRACE(amc);
      const std::string asf = find_asf_for_amc(amc);
      ASSERT_FALSE(asf.empty());
      const std::string actor = fs::path(amc).filename().string().substr(0, 6);
      EXPECT_EQ(fs::path(asf).filename().string(), actor + ".asf");
      auto clip = read_asf_amc(asf, amc);
      ASSERT_TRUE(clip.ok()) << clip.error().to_string();
      const Motion& m = clip->motion;
      const auto expected = expected_frames().find(fs::path(amc).filename().string());
      ASSERT_NE(expected, expected_frames().end());
      EXPECT_EQ(m.frame_count, expected->second);
      EXPECT_EQ(m.joint_count(), 31) << "root + 30 bones";
      EXPECT_EQ(m.skeleton.end_sites.size(), 7u);
      EXPECT_NEAR(m.fps(), 120.0, 1e-9);
      EXPECT_TRUE(validate_motion(m).ok()) << validate_motion(m).error().message;
      const float unit = static_cast<float>(clip->length_unit_m);
      EXPECT_NEAR(unit, 0.0254f / 0.45f, 1e-6f);

      // Rest pose: upright, with the height of an adult.
      const Skeleton& s = m.skeleton;
      std::vector<Quat> identity(static_cast<size_t>(s.joint_count()));
      std::vector<Vec3> rest(s.offsets);
      std::vector<Transform> g(identity.size());
      forward_kinematics(s, identity, rest, g);
      std::vector<Vec3> ends(s.end_sites.size());
      end_site_positions(s, g, ends);
      float top = -1e9f, bottom = 1e9f;
      for (const Transform& t : g) top = std::max(top, t.translation.y);
      for (Vec3 p : ends) top = std::max(top, p.y), bottom = std::min(bottom, p.y);
      for (const Transform& t : g) bottom = std::min(bottom, t.translation.y);
      const float height = (top - bottom) * unit;
      EXPECT_GT(height, 1.3f);
      EXPECT_LT(height, 2.1f);

      // First frame: standing on the floor (y = 0), head over root over feet.
      forward_kinematics(m, 0, g);
      end_site_positions(s, g, ends);
      const float head = g[static_cast<size_t>(joint(s, "head"))].translation.y;
      const float root = g[0].translation.y;
      const float lfoot = g[static_cast<size_t>(joint(s, "lfoot"))].translation.y;
      const float rfoot = g[static_cast<size_t>(joint(s, "rfoot"))].translation.y;
      EXPECT_GT(head, root + 0.4f / unit);
      EXPECT_GT(root, std::max(lfoot, rfoot) + 0.5f / unit);
      float lowest = 1e9f;
      for (Vec3 p : ends) lowest = std::min(lowest, p.y);
      EXPECT_NEAR(lowest * unit, 0.0f, 0.1f) << "toes near the floor";
      ++loaded;
    }
  }
  EXPECT_EQ(loaded, 28);
}

// An independent reading of the Acclaim documentation, in its own row-vector
// form: v' = v * L with L = C^-1 * M * C * B, where C is built from `axis`
// (rotations applied in listed order, i.e. C = Rx * Ry * Rz for XYZ as row
// matrices), M from the dof values in listed order, and B is the bone's
// offset from its parent (the parent's direction * length). Plain 3x3
// matrices, its own ASF/AMC scanning; compared with the reader plus fg's FK.
struct Mat3 {
  std::array<std::array<double, 3>, 3> m{};
};
using V3 = std::array<double, 3>;

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r.m[i][j] += a.m[i][k] * b.m[k][j];
  return r;
}
Mat3 transpose(const Mat3& a) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  return r;
}
Mat3 eye() {
  Mat3 r;
  for (int i = 0; i < 3; ++i) r.m[i][i] = 1.0;
  return r;
}
// Row-vector rotation (v * R) by `deg` degrees about axis 0/1/2.
Mat3 row_rotation(int axis, double deg) {
  const double a = deg * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
  Mat3 r = eye();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r.m[i][i] = c;
  r.m[i][j] = s;
  r.m[j][i] = -s;
  r.m[j][j] = c;
  return r;
}
V3 vm(const V3& v, const Mat3& a) {
  V3 r{};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) r[j] += v[i] * a.m[i][j];
  return r;
}

struct RefBone {
  V3 direction{};
  double length = 0.0;
  V3 axis{};
  std::string axis_order = "XYZ";
  std::vector<std::string> dofs;
  std::string parent;
};

std::vector<std::vector<std::string>> token_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::vector<std::string>> lines;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<std::string> tokens;
    for (std::string t; ss >> t;) tokens.push_back(t);
    if (!tokens.empty() && tokens[0][0] != '#') lines.push_back(tokens);
  }
  return lines;
}

std::map<std::string, RefBone> reference_asf(const std::string& path) {
  std::map<std::string, RefBone> bones;
  std::string section, current;
  bones["root"];
  for (const auto& t : token_lines(path)) {
    if (t[0][0] == ':') {
      section = t[0];
      continue;
    }
    if (section == ":root") {
      RefBone& r = bones["root"];
      if (t[0] == "order") {
        r.dofs.assign(t.begin() + 1, t.end());
        for (std::string& d : r.dofs)
          for (char& ch : d) ch = static_cast<char>(std::tolower(ch));
      }
      if (t[0] == "axis") r.axis_order = t[1];
      if (t[0] == "orientation") r.axis = {std::stod(t[1]), std::stod(t[2]), std::stod(t[3])};
    } else if (section == ":bonedata") {
      if (t[0] == "name") current = t[1];
      if (current.empty()) continue;  // "begin", "id" come before the name
      RefBone& b = bones[current];
      if (t[0] == "direction") b.direction = {std::stod(t[1]), std::stod(t[2]), std::stod(t[3])};
      if (t[0] == "length") b.length = std::stod(t[1]);
      if (t[0] == "axis") {
        b.axis = {std::stod(t[1]), std::stod(t[2]), std::stod(t[3])};
        b.axis_order = t[4];
      }
      if (t[0] == "dof") b.dofs.assign(t.begin() + 1, t.end());
      if (t[0] == "end") current.clear();
    } else if (section == ":hierarchy" && t[0] != "begin" && t[0] != "end") {
      for (size_t i = 1; i < t.size(); ++i) bones[t[i]].parent = t[0];
    }
  }
  return bones;
}

Mat3 axis_matrix(const RefBone& b) {
  Mat3 c = eye();
  for (char axis : b.axis_order) {
    const int k = axis - 'X';
    c = mul(c, row_rotation(k, b.axis[static_cast<size_t>(k)]));
  }
  return c;
}

// World positions of every bone's start and end in AMC frame `frame_number`.
void reference_pose(const std::map<std::string, RefBone>& bones, const std::string& amc_path,
                    int frame_number, std::map<std::string, V3>& starts,
                    std::map<std::string, V3>& ends) {
  std::map<std::string, std::vector<double>> values;
  bool in_frame = false;
  for (const auto& t : token_lines(amc_path)) {
    if (t.size() == 1 && std::isdigit(static_cast<unsigned char>(t[0][0]))) {
      in_frame = std::stoi(t[0]) == frame_number;
      continue;
    }
    if (!in_frame) continue;
    for (size_t i = 1; i < t.size(); ++i) values[t[0]].push_back(std::stod(t[i]));
  }
  struct World {
    Mat3 r;
    V3 t;
  };
  std::map<std::string, World> world;
  // Parents before children: repeat until every bone is placed.
  while (world.size() < bones.size()) {
    for (const auto& [name, b] : bones) {
      if (world.count(name) || (name != "root" && !world.count(b.parent))) continue;
      Mat3 m = eye();
      V3 translation{};
      const std::vector<double>& v = values[name];
      for (size_t i = 0; i < b.dofs.size() && i < v.size(); ++i) {
        const std::string& d = b.dofs[i];
        if (d[0] == 'r') m = mul(m, row_rotation(d[1] - 'x', v[i]));
        if (d[0] == 't') translation[static_cast<size_t>(d[1] - 'x')] = v[i];
      }
      const Mat3 c = axis_matrix(b);
      const Mat3 local = mul(mul(transpose(c), m), c);
      World w;
      if (name == "root") {
        w = {local, translation};
      } else {
        const World& p = world.at(b.parent);
        V3 offset{};
        if (b.parent != "root") {
          const RefBone& pb = bones.at(b.parent);
          for (int k = 0; k < 3; ++k) offset[static_cast<size_t>(k)] = pb.direction[k] * pb.length;
        }
        const V3 moved = vm(offset, p.r);
        w.r = mul(local, p.r);
        for (int k = 0; k < 3; ++k) w.t[static_cast<size_t>(k)] = moved[k] + p.t[k];
      }
      world[name] = w;
      V3 tip{};
      for (int k = 0; k < 3; ++k) tip[static_cast<size_t>(k)] = b.direction[k] * b.length;
      const V3 tip_world = vm(tip, w.r);
      starts[name] = w.t;
      for (int k = 0; k < 3; ++k) ends[name][static_cast<size_t>(k)] = tip_world[k] + w.t[k];
    }
  }
}

TEST(AsfAmcReaderData, AxisYRunsAlongLimbs) {
  // Evidence for the reading of `axis ... XYZ` (x applied first): with it,
  // Vicon's bone frames have their y axis along the limb bones (so the
  // wrist's lone `ry` dof is the forearm twist); with the opposite order
  // only the bones whose axis has a single non-zero angle line up.
  FG_REQUIRE_MOCAP();
  for (const char* actor : {"HDM_bd", "HDM_bk", "HDM_dg"}) {
    const auto bones = reference_asf(test::mocap_dir() + "/sneak/hdm05/" + actor + ".asf");
    int aligned = 0, aligned_reversed = 0, multi_axis = 0;
    for (const char* name :
         {"lfemur", "ltibia", "rfemur", "rtibia", "lhumerus", "lradius", "lwrist", "lhand",
          "lfingers", "lthumb", "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb"}) {
      const RefBone& b = bones.at(name);
      RefBone reversed = b;
      std::reverse(reversed.axis_order.begin(), reversed.axis_order.end());
      auto along = [&](const RefBone& r) {
        const V3 y = axis_matrix(r).m[1];  // C's y axis in world (row form)
        double d = 0.0;
        for (size_t k = 0; k < 3; ++k) d += y[k] * b.direction[k];
        return std::fabs(d) > 0.99;
      };
      aligned += along(b);
      aligned_reversed += along(reversed);
      multi_axis += std::count_if(b.axis.begin(), b.axis.end(),
                                  [](double a) { return std::fabs(a) > 1e-3; }) > 1;
      EXPECT_TRUE(along(b)) << actor << " " << name;
    }
    EXPECT_EQ(multi_axis, 12) << actor;
    EXPECT_EQ(aligned_reversed, 16 - multi_axis) << actor;
    EXPECT_EQ(aligned, 16) << actor;
  }
}

TEST(AsfAmcReaderData, MatchesIndependentAcclaimTransformChain) {
  FG_REQUIRE_MOCAP();
  const std::string dir = test::mocap_dir();
  const struct {
    const char* asf;
    const char* amc;
  } cases[] = {
      {"sneak/hdm05/HDM_bd.asf", "sneak/hdm05/HDM_bd_sneak2StepsLStart_001_120.amc"},
      {"kicks/hdm05/HDM_dg.asf", "kicks/hdm05/HDM_dg_kickLFront1Reps_013_120.amc"},
  };
  for (const auto& c : cases) {
    auto clip = read_asf_amc(dir + "/" + c.asf, dir + "/" + c.amc);
    ASSERT_TRUE(clip.ok()) << clip.error().to_string();
    const Motion& m = clip->motion;
    const Skeleton& s = m.skeleton;
    const auto bones = reference_asf(dir + "/" + c.asf);
    ASSERT_EQ(bones.size(), static_cast<size_t>(s.joint_count()));
    for (int frame : {0, m.frame_count / 2, m.frame_count - 1}) {
      SCOPED_TRACE(std::string(c.amc) + " frame " + std::to_string(frame));
      std::map<std::string, V3> starts, ends;
      reference_pose(bones, dir + "/" + c.amc, frame + 1, starts, ends);
      std::vector<Transform> g(static_cast<size_t>(s.joint_count()));
      forward_kinematics(m, frame, g);
      std::vector<Vec3> end_positions(s.end_sites.size());
      end_site_positions(s, g, end_positions);
      for (int j = 0; j < s.joint_count(); ++j) {
        const std::string& name = s.names[static_cast<size_t>(j)];
        const V3 p = starts.at(name);
        const Vec3 expected{static_cast<float>(p[0]), static_cast<float>(p[1]),
                            static_cast<float>(p[2])};
        expect_near(g[static_cast<size_t>(j)].translation, expected, 2e-3f, name);
      }
      for (size_t e = 0; e < s.end_sites.size(); ++e) {
        const std::string& name = s.names[static_cast<size_t>(s.end_sites[e].joint)];
        const V3 p = ends.at(name);
        const Vec3 expected{static_cast<float>(p[0]), static_cast<float>(p[1]),
                            static_cast<float>(p[2])};
        expect_near(end_positions[e], expected, 2e-3f, name + " end");
      }
    }
  }
}

}  // namespace
}  // namespace fg
