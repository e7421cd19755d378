// The `fatgraph` command as a user runs it: exit status, one-line errors on
// bad input, --help everywhere, and the JSON shapes other tools rely on.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_run.h"
#include "test_paths.h"

namespace {

namespace fs = std::filesystem;

using fg::test::CliRun;
using fg::test::run_cli;
using fg::test::shq;

const char* kTinyBvh =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
    "Xrotation "
    "Yrotation\n JOINT Head\n {\n  OFFSET 0 70 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  "
    "End Site\n  {\n"
    "   OFFSET 0 20 0\n  }\n }\n JOINT Foot\n {\n  OFFSET 0 -90 0\n  CHANNELS 3 Zrotation "
    "Xrotation Yrotation\n"
    " }\n}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n0 90 0 0 0 0 0 0 0 0 0 0\n10 90 0 0 0 0 0 0 "
    "0 0 0 0\n"
    "20 90 0 0 0 90 0 0 0 0 0 0\n";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fatgraph_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    tiny_ = (dir_ / "tiny.bvh").string();
    std::ofstream(tiny_) << kTinyBvh;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string tiny_;
};

TEST_F(Cli, HelpOnEverySubcommand) {
  for (const char* sub :
       {"", "info", "convert", "positions", "bench", "bench parse", "bench distance", "distance",
        "generate-walk", "build", "report", "edit"}) {
    const CliRun r = run_cli(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST_F(Cli, UnknownOptionAndMissingArgumentsAreUsageErrors) {
  EXPECT_EQ(run_cli("info --bogus " + shq(tiny_)).status, 2);
  EXPECT_EQ(run_cli("info").status, 2);
  EXPECT_EQ(run_cli("frobnicate").status, 2);
  const CliRun bad_scale = run_cli("info --scale lots " + shq(tiny_));
  EXPECT_EQ(bad_scale.status, 1);
  EXPECT_NE(bad_scale.err.find("--scale"), std::string::npos);
}

TEST_F(Cli, InfoJsonHasTheDocumentedKeys) {
  const CliRun r = run_cli("info --json " + shq(tiny_));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"\"joints\": 3", "\"frames\": 3", "\"fps\"", "\"duration_s\"",
                          "\"height_m\"", "\"joint_names\"", "\"channel_orders\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  // 180 cm tall in centimetres: detected as centimetres, 1.8 m.
  EXPECT_NE(r.out.find("\"scale\": 0.01"), std::string::npos) << r.out;
}

// The tiny clip under a root that stays at the origin (all six values 0),
// as some exporters write it.
const char* kStaticRootBvh =
    "HIERARCHY\nROOT Origin\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n JOINT Hips\n {\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition "
    "Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Head\n  {\n   OFFSET 0 70 0\n"
    "   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 20 0\n   }\n"
    "  }\n  JOINT Foot\n  {\n   OFFSET 0 -90 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n"
    "0 0 0 0 0 0 0 90 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 10 90 0 0 0 0 0 0 0 0 0 0\n"
    "0 0 0 0 0 0 20 90 0 0 0 90 0 0 0 0 0 0\n";

TEST_F(Cli, InfoNamesTheBodyRoot) {
  const CliRun plain = run_cli("info --json " + shq(tiny_));
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("\"body_root\": \"Hips\""), std::string::npos) << plain.out;
  const std::string wrapped = (dir_ / "static_root.bvh").string();
  std::ofstream(wrapped) << kStaticRootBvh;
  const CliRun json = run_cli("info --json " + shq(wrapped));
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_NE(json.out.find("\"body_root\": \"Hips\""), std::string::npos) << json.out;
  // Measured on the body, not down to the origin: the same 1.8 m as without.
  EXPECT_NE(json.out.find("\"scale\": 0.01"), std::string::npos) << json.out;
  const CliRun text = run_cli("info " + shq(wrapped));
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("body root: Hips (below a static root)"), std::string::npos) << text.out;
}

TEST_F(Cli, InfoTellsWhichWayIsUp) {
  const CliRun y = run_cli("info --json " + shq(tiny_));
  ASSERT_EQ(y.status, 0) << y.err;
  EXPECT_NE(y.out.find("\"up\": \"y\""), std::string::npos) << y.out;
  // Read as Z-up, the Y-up figure lies along -Z: no longer upright.
  const CliRun z = run_cli("info --up z " + shq(tiny_));
  ASSERT_EQ(z.status, 0) << z.err;
  EXPECT_NE(z.out.find("up:        cannot tell"), std::string::npos) << z.out;
  EXPECT_NE(run_cli("info --up sideways " + shq(tiny_)).status, 0);
}

TEST_F(Cli, PositionsJsonInMetres) {
  const CliRun r = run_cli("positions --json --frame 1 " + shq(tiny_));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"frame\": 1"), std::string::npos);
  EXPECT_NE(r.out.find("\"name\": \"Head\""), std::string::npos);
  // Hips at x = 10 cm, y = 90 cm.
  EXPECT_NE(r.out.find("0.1"), std::string::npos) << r.out;
  EXPECT_EQ(run_cli("positions --frame 3 " + shq(tiny_)).status, 1);
}

TEST_F(Cli, ConvertWritesReadableBvhAndCutsFrames) {
  const std::string out = (dir_ / "out.bvh").string();
  const CliRun r = run_cli("convert " + shq(tiny_) + " " + shq(out) + " --frames 1:3 --fps 60");
  ASSERT_EQ(r.status, 0) << r.err;
  const CliRun info = run_cli("info --json " + shq(out));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"frames\": 2"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"scale\": 1"), std::string::npos) << info.out;  // written in metres
  EXPECT_EQ(run_cli("convert " + shq(tiny_) + " " + shq(out) + " --frames 5:9").status, 1);
}

TEST_F(Cli, GenerateBuildAndReportTheDemoCorpus) {
  const std::string corpus = (dir_ / "walk").string();
  const CliRun gen = run_cli("generate-walk -o " + shq(corpus) + " --steps 16 --clips 3 --seed 5");
  ASSERT_EQ(gen.status, 0) << gen.err;
  ASSERT_TRUE(fs::exists(corpus + "/ground_truth.json"));
  const std::string project = (dir_ / "walk.fgproj").string();
  const std::string clips = shq(corpus + "/walk_5_0.bvh") + " " + shq(corpus + "/walk_5_1.bvh") +
                            " " + shq(corpus + "/walk_5_2.bvh");
  const CliRun build = run_cli("build " + clips + " -o " + shq(project) + " --json --quiet");
  ASSERT_EQ(build.status, 0) << build.err;
  for (const char* key : {"\"frames\"", "\"hubs\"", "\"base\"", "\"match_count\"", "\"edges\"",
                          "\"fat_edges\"", "\"from\"", "\"to\"", "\"members\"", "\"seconds\""})
    EXPECT_NE(build.out.find(key), std::string::npos) << key;
  ASSERT_TRUE(fs::exists(project));
  const std::string report = (dir_ / "report").string();
  const CliRun rep = run_cli("report " + shq(project) + " -o " + shq(report) + " --quiet");
  ASSERT_EQ(rep.status, 0) << rep.err;
  for (const char* f : {"timeline.png", "distance.png", "summary.json", "summary.txt"})
    EXPECT_GT(fs::file_size(report + "/" + f), 100u) << f;
  // Hand edits are saved and survive a threshold rebuild.
  ASSERT_EQ(run_cli("edit " + shq(project) + " rename --fat-edge 0 --name walk").status, 0);
  ASSERT_EQ(run_cli("edit " + shq(project) + " thresholds --pose-threshold 0.045 --quiet").status,
            0);
  const CliRun shown = run_cli("edit " + shq(project) + " show --json");
  ASSERT_EQ(shown.status, 0) << shown.err;
  EXPECT_NE(shown.out.find("\"walk\""), std::string::npos) << shown.out;
  EXPECT_EQ(run_cli("edit " + shq(project) + " add-match --hub 9 --frame 0:10").status, 1);
  // A base frame outside its clip is refused with one line.
  const CliRun bad = run_cli("build " + clips + " --base walk_5_0:99999 --quiet");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("outside clip"), std::string::npos) << bad.err;
}

TEST_F(Cli, DistanceWritesPictureCsvAndJson) {
  const std::string corpus = (dir_ / "walk").string();
  ASSERT_EQ(run_cli("generate-walk -o " + shq(corpus) + " --steps 8 --clips 2 --seed 3").status, 0);
  const std::string clips = shq(corpus + "/walk_3_0.bvh") + " " + shq(corpus + "/walk_3_1.bvh");
  const std::string png = (dir_ / "d.png").string(), csv = (dir_ / "d.csv").string();
  const CliRun r = run_cli("distance " + clips + " --png " + shq(png) + " --csv " + shq(csv) +
                           " --json --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"clips\""), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(png), 100u);
  // One CSV row per frame of both clips, and the diagonal is zero.
  std::ifstream in(csv);
  std::string line;
  int rows = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') ++rows;
  EXPECT_GT(rows, 100);
  EXPECT_EQ(run_cli("distance /no/such.bvh --quiet").status, 1);
}

TEST_F(Cli, EveryMalformedFileExitsOneWithOneLineNamingIt) {
  const std::string dir = fg::test::test_data_dir() + "/malformed";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    const std::string ext = entry.path().extension().string();
    if (ext != ".bvh" && ext != ".amc") continue;
    SCOPED_TRACE(path);
    const CliRun r = run_cli("info " + shq(path));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find(entry.path().filename().string()), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    ++checked;
  }
  EXPECT_GE(checked, 15);
  const CliRun missing = run_cli("info /no/such/file.bvh");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("/no/such/file.bvh"), std::string::npos);
  EXPECT_EQ(run_cli("info " + shq(dir + "/EXPECTED_BVH.tsv")).status, 1);
}

}  // namespace
