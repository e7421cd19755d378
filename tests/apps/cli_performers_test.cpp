// `fatgraph build` on a corpus of several performers: one line per clip
// that was mapped onto the character skeleton, --skeleton and --joint-map,
// and one-line errors naming the clip and joint or the map's file and line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"
#include "test_paths.h"

namespace {

namespace fs = std::filesystem;

using fg::test::CliRun;
using fg::test::run_cli;
using fg::test::shq;

class CliPerformers : public ::testing::Test {
 protected:
  void SetUp() override {
    if (fg::test::mocap_dir().empty()) GTEST_SKIP() << "no real mocap: skipping";
    dir_ = fs::temp_directory_path() / ("fatgraph_cli_performers_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    sneak_ = fg::test::mocap_dir() + "/sneak/hdm05/";
    clips_ = shq(sneak_ + "HDM_bd_sneak2StepsLStart_001_120.amc") + " " +
             shq(sneak_ + "HDM_bk_sneak2StepsLStart_004_120.amc") + " " +
             shq(sneak_ + "HDM_dg_sneak2StepsLStart_007_120.amc");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string file(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  fs::path dir_;
  std::string sneak_, clips_;
};

TEST_F(CliPerformers, BuildSaysHowEachClipIsMapped) {
  const std::string project = (dir_ / "s.fgproj").string();
  const CliRun r = run_cli("build --quiet " + clips_ + " -o " + shq(project));
  ASSERT_EQ(r.status, 0) << r.err;
  // bd is the character: only bk and dg get a line, with their scale.
  EXPECT_EQ(r.out.find("clip 0 ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("clip 1 (HDM_bk_sneak2StepsLStart_004_120.amc): root translation x 0.88"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("clip 2 (HDM_dg_sneak2StepsLStart_007_120.amc): root translation x 1.003"),
            std::string::npos)
      << r.out;

  // Another character, and a map that renames a thumb away.
  const std::string map = file("thumbs.map", "# HDM05 thumbs\nlthumb left_thumb  # unknown\n");
  const CliRun other = run_cli("build --quiet --json --skeleton " + shq(sneak_ + "HDM_dg.asf") +
                               " " + clips_ + " -o " + shq(project) + " --joint-map " + shq(map));
  // The map names a joint the character lacks: refused with its line.
  EXPECT_EQ(other.status, 1);
  EXPECT_EQ(other.err, "fatgraph: error: " + map +
                           ":2: 'left_thumb' is no joint of the "
                           "character skeleton\n");
  // Thumbs swapped by the map hang from the wrong wrists: another topology.
  const std::string swap = file("swap.map", "lthumb rthumb\nrthumb lthumb\n");
  const CliRun crossed = run_cli("build --quiet --skeleton " + shq(sneak_ + "HDM_dg.asf") + " " +
                                 clips_ + " -o " + shq(project) + " --joint-map " + shq(swap));
  EXPECT_EQ(crossed.status, 1);
  EXPECT_EQ(crossed.err, "fatgraph: error: " + sneak_ +
                             "HDM_bd_sneak2StepsLStart_001_120.amc: joint 'rthumb' hangs from "
                             "'rwrist' here but from 'lwrist' in the character: another skeleton "
                             "topology\n");
  const std::string good = file("good.map", "lthumb lthumb  # as it is\n");
  const CliRun swapped =
      run_cli("build --quiet --json --skeleton " + shq(sneak_ + "HDM_dg.asf") + " " + clips_ +
              " -o " + shq(project) + " --joint-map " + shq(good));
  ASSERT_EQ(swapped.status, 0) << swapped.err;
  EXPECT_NE(swapped.out.find("\"mapping\""), std::string::npos);
  std::ifstream in(project);
  const std::string saved((std::istreambuf_iterator<char>(in)), {});
  // Read as JSON: the writer folds short objects onto one line, so the text's
  // layout depends on how long the paths are.
  const nlohmann::json j = nlohmann::json::parse(saved);
  ASSERT_TRUE(j.contains("character")) << saved;
  EXPECT_EQ(fs::path(j["character"].value("skeleton", "")).filename(), "HDM_dg.asf") << saved;
  EXPECT_EQ(j["character"]["joint_map"], nlohmann::json::parse("[[\"lthumb\", \"lthumb\"]]"))
      << saved;
  ASSERT_EQ(j["clips"].size(), 3u) << saved;
  for (const auto& clip : j["clips"]) EXPECT_TRUE(clip.contains("root_scale")) << saved;
  // Edits re-import the clips with the recorded character and scales.
  const CliRun edit = run_cli("edit " + shq(project) + " show --json");
  EXPECT_EQ(edit.status, 0) << edit.err;
}

TEST_F(CliPerformers, RefusalsAreOneLineNamingClipAndJointOrMapLine) {
  const std::string cmu = fg::test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  const CliRun r = run_cli("build --quiet " + shq(cmu) + " " + clips_ + " -o " +
                           shq((dir_ / "x.fgproj").string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "fatgraph: error: " + sneak_ +
                       "HDM_bd_sneak2StepsLStart_001_120.amc: lacks joint 'Hips' of the "
                       "character's main chain (hips, spine to the head, legs to the ankles); "
                       "give other names with a joint map\n");
  const std::string bad = file("bad.map", "root root\n\n# fine so far\nlfemur\n");
  const CliRun m = run_cli("build --quiet " + clips_ + " --joint-map " + shq(bad) + " -o " +
                           shq((dir_ / "x.fgproj").string()));
  EXPECT_EQ(m.status, 1);
  EXPECT_EQ(m.err, "fatgraph: error: " + bad +
                       ":4: expected two joint names (the clip's name, then the character's), "
                       "found 1\n");
  EXPECT_FALSE(fs::exists(dir_ / "x.fgproj"));
}

// Ten two-step takes rarely come back to one pose: at the default threshold
// the largest loop is a 0.33 s piece of one take, and build says so; the
// threshold bench/quality_corpora.txt gives the sneaking joins most of them.
TEST_F(CliPerformers, BuildWarnsWhenTheLargestLoopIsAThinPiece) {
  std::string all;
  for (const auto& entry : fs::directory_iterator(sneak_)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".amc" || ext == ".AMC") all += " " + shq(entry.path().string());
  }
  const std::string project = (dir_ / "all.fgproj").string();
  const CliRun thin = run_cli("build --quiet --json" + all + " -o " + shq(project));
  ASSERT_EQ(thin.status, 0) << thin.err;
  EXPECT_NE(thin.err.find("warning: the largest loop a character can play holds 1% of the "
                          "motion (1 segment): the takes rarely come back to a pose within "
                          "the pose threshold 0.05."),
            std::string::npos)
      << thin.err;
  const auto thin_parts = nlohmann::json::parse(thin.out)["connected_parts"];
  ASSERT_FALSE(thin_parts.empty());
  EXPECT_LT(thin_parts[0]["share"].get<double>(), 0.05);

  const CliRun joined =
      run_cli("build --quiet --json --pose-threshold 0.11" + all + " -o " + shq(project));
  ASSERT_EQ(joined.status, 0) << joined.err;
  EXPECT_EQ(joined.err, "");
  const auto parts = nlohmann::json::parse(joined.out)["connected_parts"];
  ASSERT_EQ(parts.size(), 1u);
  // One take a segment: the hub's matches stand on the base's feet
  // (build --match-contacts, on by default), so the 17 segments of two fat
  // edges (71%) that the hub made when it also matched the other foot's
  // stance are now 10 of one (91%).
  EXPECT_GT(parts[0]["share"].get<double>(), 0.85);
  EXPECT_GE(parts[0]["segments"].get<int>(), 10);
}

}  // namespace
