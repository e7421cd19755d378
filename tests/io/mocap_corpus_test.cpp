// Every real file in ../shared/mocap loads, with the frame counts and rates
// that SOURCES.md (written independently of this code) lists, a plausible
// height, and an exact BVH round trip.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "test_paths.h"

namespace fg {
namespace {

struct Listed {
  int frames = 0;
  double fps = 0;
  int joints = 0;  // 0 when the table gives bones of an ASF instead
};

// Rows like "| `walk/x/144_03.bvh` | 4479 | 120 | 37.3 | 31 | 3298 | ...";
// for AMC rows the joints column reads "31 bones (ASF)".
std::map<std::string, Listed> listed_files(const std::string& dir) {
  std::map<std::string, Listed> out;
  std::ifstream in(dir + "/SOURCES.md");
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, '|');) {
      const auto a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    // cells[0] is the text before the first '|'.
    if (cells.size() < 7 || cells[1].size() < 3 || cells[1].front() != '`' ||
        cells[1].back() != '`')
      continue;
    const std::string name = cells[1].substr(1, cells[1].size() - 2);
    std::string ext = std::filesystem::path(name).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".bvh" && ext != ".amc") continue;
    Listed l;
    l.frames = std::stoi(cells[2]);
    l.fps = std::stod(cells[3]);
    l.joints = cells[5].find("bones") != std::string::npos ? 0 : std::stoi(cells[5]);
    out[name] = l;
  }
  return out;
}

std::vector<std::string> all_motion_files(const std::string& dir) {
  auto files = test::files_with_extension(dir, ".bvh");
  for (auto& f : test::files_with_extension(dir, ".amc")) files.push_back(f);
  return files;
}

TEST(MocapCorpus, EveryFileLoadsWithListedFramesRatesAndHeight) {
  FG_REQUIRE_MOCAP();
  const std::string dir = test::mocap_dir();
  const auto listed = listed_files(dir);
  ASSERT_GT(listed.size(), 80u) << "could not read the file table of SOURCES.md";
  const auto files = all_motion_files(dir);
  ASSERT_EQ(files.size(), listed.size()) << "files on disk and in SOURCES.md differ";
  for (const std::string& path : files) {
    const std::string rel = std::filesystem::relative(path, dir).string();
    SCOPED_TRACE(rel);
    auto it = listed.find(rel);
    ASSERT_NE(it, listed.end()) << "not listed in SOURCES.md";
    auto m = import_motion(path);
    ASSERT_TRUE(m) << m.error().to_string();
    EXPECT_EQ(m->motion.frame_count, it->second.frames);
    EXPECT_NEAR(m->motion.fps(), it->second.fps, 0.01);
    if (it->second.joints > 0) {
      EXPECT_EQ(m->motion.joint_count(), it->second.joints);
    }
    EXPECT_GE(m->height_m, 1.3) << "scale " << m->scale;
    EXPECT_LE(m->height_m, 2.1) << "scale " << m->scale;
    EXPECT_TRUE(validate_motion(m->motion).ok()) << validate_motion(m->motion).error().message;
  }
}

TEST(MocapCorpus, BvhRoundTripGivesSameGlobalPositions) {
  FG_REQUIRE_MOCAP();
  float worst_overall = 0.0f;
  int files = 0;
  for (const std::string& path : all_motion_files(test::mocap_dir())) {
    SCOPED_TRACE(path);
    auto m = import_motion(path);
    ASSERT_TRUE(m) << m.error().to_string();
    std::ostringstream text;
    write_bvh(text, m->motion);
    auto back = parse_bvh(text.str(), path + " (rewritten)");
    ASSERT_TRUE(back) << back.error().to_string();
    ASSERT_EQ(back->frame_count, m->motion.frame_count);
    ASSERT_EQ(back->joint_count(), m->motion.joint_count());
    const std::size_t n = static_cast<std::size_t>(back->joint_count());
    std::vector<Transform> a(n), b(n);
    std::vector<Vec3> ea(back->skeleton.end_sites.size()), eb(ea.size());
    float worst = 0.0f;
    for (int f = 0; f < back->frame_count; ++f) {
      forward_kinematics(m->motion, f, a);
      forward_kinematics(*back, f, b);
      for (std::size_t j = 0; j < n; ++j)
        worst = std::max(worst, length(a[j].translation - b[j].translation));
      end_site_positions(m->motion.skeleton, a, ea);
      end_site_positions(back->skeleton, b, eb);
      for (std::size_t e = 0; e < ea.size(); ++e) worst = std::max(worst, length(ea[e] - eb[e]));
    }
    EXPECT_LT(worst, 1e-5f) << "metres";
    worst_overall = std::max(worst_overall, worst);
    ++files;
  }
  std::printf("round trip over %d files: worst joint/end-site position difference %.3g m\n", files,
              static_cast<double>(worst_overall));
}

TEST(MocapCorpus, ExplicitScaleOverridesDetection) {
  FG_REQUIRE_MOCAP();
  const std::string path = test::mocap_dir() + "/misc/cmu_3dsmax_bvh11/scaled_131_01.bvh";
  auto detected = import_motion(path);
  ASSERT_TRUE(detected);
  EXPECT_DOUBLE_EQ(detected->scale, 1.0);  // this file is already in metres
  ImportOptions o;
  o.scale = 0.5;
  auto halved = import_motion(path, o);
  ASSERT_TRUE(halved);
  EXPECT_NEAR(halved->height_m, detected->height_m * 0.5, 1e-3);
  // Same character in CMU units and in metres: same height after detection.
  auto unscaled = import_motion(test::mocap_dir() + "/misc/cmu_3dsmax_bvh11/131_01.bvh");
  ASSERT_TRUE(unscaled);
  EXPECT_NEAR(unscaled->height_m, detected->height_m, 0.05 * detected->height_m);
}

TEST(MocapCorpus, ResampledTo30Fps) {
  FG_REQUIRE_MOCAP();
  ImportOptions o;
  o.fps = 30.0;
  auto m = import_motion(test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh", o);
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->motion.frame_count, 1120);  // 4479 frames at 120 fps
  EXPECT_NEAR(m->motion.fps(), 30.0, 1e-9);
}

}  // namespace
}  // namespace fg
