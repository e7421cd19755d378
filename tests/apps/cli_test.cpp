// The `fatgraph` command as a user runs it: exit status, one-line errors on
// bad input, --help everywhere, and the JSON shapes other tools rely on.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

// The subcommands a --help lists: CLI11 prints each under "Subcommands:" as
// its name at column 2 (a description that wraps goes deeper).
std::vector<std::string> listed_subcommands(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream in(help);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Subcommands:", 0) == 0) {
      inside = true;
      continue;
    }
    if (!inside) continue;
    if (line.size() < 3 || line[0] != ' ' || line[1] != ' ') break;
    if (line[2] == ' ') continue;
    names.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  return names;
}

// Every subcommand, found by walking the help itself (so a new one is
// covered without editing this list): its --help exits 0 with a usage line
// naming it, and the options it takes.
TEST_F(Cli, HelpOnEverySubcommand) {
  struct Command {
    std::string name;  // "edit show"
    std::string argv;  // "edit PROJECT show": edit's positionals come first
  };
  std::vector<Command> pending{{"", ""}};
  std::vector<std::string> seen;
  while (!pending.empty()) {
    const Command command = pending.back();
    pending.pop_back();
    SCOPED_TRACE("fatgraph " + command.argv + " --help");
    const CliRun r = run_cli(command.argv + (command.argv.empty() ? "" : " ") + "--help");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const std::size_t at = r.out.find("Usage: ");
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string usage = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(usage.find("fatgraph" + (command.name.empty() ? "" : " " + command.name) + " "),
              std::string::npos)
        << usage;
    EXPECT_NE(r.out.find("Options:"), std::string::npos) << r.out;
    // Positionals the usage asks for before SUBCOMMAND ("project"): a
    // placeholder each, for the subcommands' own --help.
    std::string before_sub;
    if (const std::size_t sub_at = usage.find(" SUBCOMMAND"); sub_at != std::string::npos) {
      std::istringstream words(usage.substr(0, sub_at));
      std::string word;
      bool after_options = false;
      while (words >> word) {
        if (after_options) before_sub += " " + word;
        if (word == "[OPTIONS]") after_options = true;
      }
    }
    for (const std::string& sub : listed_subcommands(r.out))
      pending.push_back({command.name.empty() ? sub : command.name + " " + sub,
                         command.argv + before_sub + (command.argv.empty() ? "" : " ") + sub});
    seen.push_back(command.name);
  }
  // The tree as it stands: the top level, 15 commands, bench's 5 and edit's
  // 10. A command that vanishes from the help fails here.
  EXPECT_GE(seen.size(), 31u);
  for (const char* known : {"info", "build", "compile", "synth", "param", "evaluate-param", "demo",
                            "bench runtime", "bench quality", "edit show", "edit thresholds"})
    EXPECT_NE(std::find(seen.begin(), seen.end(), known), seen.end()) << known;
}

TEST_F(Cli, UnknownOptionAndMissingArgumentsAreUsageErrors) {
  EXPECT_EQ(run_cli("info --bogus " + shq(tiny_)).status, 2);
  EXPECT_EQ(run_cli("info").status, 2);
  EXPECT_EQ(run_cli("frobnicate").status, 2);
  const CliRun bad_scale = run_cli("info --scale lots " + shq(tiny_));
  EXPECT_EQ(bad_scale.status, 1);
  EXPECT_NE(bad_scale.err.find("--scale"), std::string::npos);
  // A flag that needs another: mirrored hubs need the mirrored clips.
  for (const char* command : {"build ", "bench quality "}) {
    const CliRun lone = run_cli(std::string(command) + "--mirror-hubs " + shq(tiny_));
    EXPECT_EQ(lone.status, 2) << command;
    EXPECT_NE(lone.err.find("--mirror"), std::string::npos) << lone.err;
  }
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
  // kTinyBvh with its last frame's hips turned 90 degrees about +X, and its
  // forward kinematics by hand: the hips at (20, 90, 0) cm take the head's
  // offset (0, 70, 0) to (0, 0, 70) and the foot's (0, -90, 0) to
  // (0, 0, -90); centimetres (a 1.8 m figure) read as metres.
  std::string text = kTinyBvh;
  const std::string last = "20 90 0 0 0 90 0 0 0 0 0 0\n";
  ASSERT_NE(text.find(last), std::string::npos);
  text.replace(text.find(last), last.size(), "20 90 0 0 90 0 0 0 0 0 0 0\n");
  const std::string tilted = (dir_ / "tilted.bvh").string();
  std::ofstream(tilted) << text;
  const CliRun r = run_cli("positions --json --frame 2 " + shq(tilted));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["frame"], 2);
  const std::vector<std::pair<std::string, std::array<double, 3>>> expected = {
      {"Hips", {0.2, 0.9, 0.0}}, {"Head", {0.2, 0.9, 0.7}}, {"Foot", {0.2, 0.9, -0.9}}};
  ASSERT_EQ(json["joints"].size(), expected.size()) << r.out;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& joint = json["joints"][k];
    EXPECT_EQ(joint["name"], expected[k].first);
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(joint["position"][axis].get<double>(), expected[k].second[axis], 1e-5)
          << expected[k].first << " axis " << axis;
  }
  EXPECT_EQ(run_cli("positions --frame 3 " + shq(tilted)).status, 1);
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
  // The graph against the generator's ground truth: one hub, and one fat
  // edge from it to itself holding every full gait cycle, each member one
  // cycle long (a hub at any phase cuts each clip at one frame per cycle).
  const auto summary = nlohmann::json::parse(build.out);
  std::ifstream truth_file(corpus + "/ground_truth.json");
  const auto truth = nlohmann::json::parse(truth_file);
  int cycles = 0, shortest = 1 << 30, longest = 0;
  for (const auto& clip : truth["clips"]) {
    cycles += clip["full_cycles"].get<int>();
    for (const auto& cycle : clip["cycles"]) {
      const int frames = cycle[1].get<int>() - cycle[0].get<int>();
      shortest = std::min(shortest, frames);
      longest = std::max(longest, frames);
    }
  }
  ASSERT_EQ(summary["hubs"].size(), 1u) << build.out;
  ASSERT_EQ(summary["fat_edges"].size(), 1u) << build.out;
  const auto& walk = summary["fat_edges"][0];
  EXPECT_EQ(walk["from"], 0);
  EXPECT_EQ(walk["to"], 0);
  const int members = walk["members"].get<int>();
  EXPECT_GE(members, cycles);
  EXPECT_LE(members, cycles + 3);  // at most a cycle more per clip
  EXPECT_EQ(summary["edges"].get<int>(), members);
  // Each clip's matches bound its edges: one more match than edges per clip.
  EXPECT_EQ(summary["hubs"][0]["match_count"].get<int>(), members + 3);
  EXPECT_GE(walk["frames_min"].get<int>(), shortest - 2);
  EXPECT_LE(walk["frames_max"].get<int>(), longest + 2);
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
  // A folder is its motion files: the same graph from the corpus folder
  // (ground_truth.json is no motion file), and a folder without any is
  // refused by name.
  const CliRun folder = run_cli("build " + shq(corpus) + " --json --quiet");
  ASSERT_EQ(folder.status, 0) << folder.err;
  const auto from_folder = nlohmann::json::parse(folder.out);
  EXPECT_EQ(from_folder["hubs"], summary["hubs"]);
  EXPECT_EQ(from_folder["fat_edges"], summary["fat_edges"]);
  fs::create_directories(dir_ / "empty");
  const CliRun empty = run_cli("build " + shq((dir_ / "empty").string()) + " --quiet");
  EXPECT_EQ(empty.status, 1);
  EXPECT_NE(empty.err.find("no motion files"), std::string::npos) << empty.err;
  // A base frame outside its clip is refused with one line.
  const CliRun bad = run_cli("build " + clips + " --base walk_5_0:99999 --quiet");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("out of range for clip 0"), std::string::npos) << bad.err;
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
  // One CSV row per frame of both clips, one column per frame: a square
  // matrix whose diagonal is zero (a pose is at distance 0 from itself),
  // which is symmetric, and whose largest entry is the one --json reports.
  std::ifstream in(csv);
  std::vector<std::vector<double>> d;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<double>& row = d.emplace_back();
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
  }
  const auto json = nlohmann::json::parse(r.out);
  int frames = 0;
  for (const auto& c : json["clips"]) frames += c["frames"].get<int>();
  ASSERT_GT(frames, 100);
  ASSERT_EQ(static_cast<int>(d.size()), frames);
  double largest = 0.0, asymmetry = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    ASSERT_EQ(d[i].size(), d.size()) << "row " << i;
    EXPECT_EQ(d[i][i], 0.0) << "frame " << i;
    for (std::size_t j = 0; j < i; ++j) {
      largest = std::max(largest, d[i][j]);
      asymmetry = std::max(asymmetry, std::abs(d[i][j] - d[j][i]));
    }
  }
  EXPECT_GT(largest, 0.0);
  EXPECT_LE(asymmetry, 1e-6 * largest);
  EXPECT_NEAR(largest, json["max_distance"].get<double>(), 1e-6 * largest);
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

// kTinyBvh's figure with `frames` frames of `frame_time` and the head joint
// called `head`.
std::string figure_bvh(int frames, const std::string& frame_time,
                       const std::string& head = "Head") {
  std::string text = kTinyBvh;
  text = text.substr(0, text.find("MOTION"));
  text.replace(text.find("JOINT Head"), 10, "JOINT " + head);
  text += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: " + frame_time + "\n";
  for (int f = 0; f < frames; ++f)
    text += std::to_string(f) + " 90 0 0 " + std::to_string(f % 7) + " 0 0 0 0 0 0 0\n";
  return text;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void expect_one_line_error(const CliRun& r, int status, const std::string& needle) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

// A small walking corpus and its project, for the tests that need a graph.
class CliProject : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    corpus_ = (dir_ / "walk").string();
    ASSERT_EQ(run_cli("generate-walk -o " + shq(corpus_) + " --steps 8 --clips 2 --seed 4").status,
              0);
    clip0_ = corpus_ + "/walk_4_0.bvh";
    clip1_ = corpus_ + "/walk_4_1.bvh";
    project_ = (dir_ / "walk.fgproj").string();
    const CliRun b =
        run_cli("build " + shq(clip0_) + " " + shq(clip1_) + " -o " + shq(project_) + " --quiet");
    ASSERT_EQ(b.status, 0) << b.err;
  }
  // Replaces the first `from` in the project file by `to`.
  void edit_project(const std::string& from, const std::string& to) {
    std::string text = read_all(project_);
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(project_, std::ios::binary) << text;
  }
  std::string corpus_, clip0_, clip1_, project_;
};

TEST_F(Cli, OverlongNumbersAreUsageErrors) {
  for (const char* base : {"99999999999999999999:0", "0:99999999999999999999", "0:-1", "0"}) {
    SCOPED_TRACE(base);
    const CliRun r = run_cli("build " + shq(tiny_) + " --base " + base);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(run_cli("edit p.fgproj add-hub --frame " + std::string(base)).status, 2);
  }
}

TEST_F(Cli, NonUtf8NamesAreEscapedInJson) {
  const std::string latin1 = (dir_ / "caf\xe9.bvh").string();
  std::ofstream(latin1) << figure_bvh(3, "0.0333333", "Sp\xfcne");
  const CliRun info = run_cli("info --json " + shq(latin1));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("Sp\\\\xfcne"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("caf\\\\xe9.bvh"), std::string::npos) << info.out;
  const CliRun pos = run_cli("positions --json --frame 0 " + shq(latin1));
  ASSERT_EQ(pos.status, 0) << pos.err;
  EXPECT_NE(pos.out.find("Sp\\\\xfcne"), std::string::npos) << pos.out;
  const CliRun bench = run_cli("bench parse --repeats 1 --json --file " + shq(latin1));
  ASSERT_EQ(bench.status, 0) << bench.err;
  EXPECT_NE(bench.out.find("caf\\\\xe9.bvh"), std::string::npos) << bench.out;
}

TEST_F(CliProject, NonUtf8JsonOutputOfDistanceAndReport) {
  const std::string latin1 = (dir_ / "caf\xe9.bvh").string();
  fs::copy_file(clip0_, latin1);
  const CliRun d = run_cli("distance --json --quiet " + shq(latin1));
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_NE(d.out.find("caf\\\\xe9.bvh"), std::string::npos) << d.out;
  const std::string linked = (dir_ / "w\xe4lk.fgproj").string();
  fs::copy_file(project_, linked);
  const std::string report = (dir_ / "report").string();
  const CliRun r = run_cli("report " + shq(linked) + " -o " + shq(report) + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(read_all(report + "/summary.json").find("w\\\\xe4lk"), std::string::npos);
  for (const auto& e : fs::directory_iterator(report))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(CliProject, NonUtf8PathOrNameIsRefusedBeforeSaving) {
  const std::string latin1 = (dir_ / "caf\xe9.bvh").string();
  fs::copy_file(clip0_, latin1);
  const std::string out = (dir_ / "u.fgproj").string();
  expect_one_line_error(run_cli("build " + shq(latin1) + " -o " + shq(out) + " --quiet"), 1,
                        "not valid UTF-8");
  EXPECT_FALSE(fs::exists(out));
  const std::string before = read_all(project_);
  expect_one_line_error(
      run_cli("edit " + shq(project_) + " rename --fat-edge 0 --name 'l\xe4ufer'"), 1,
      "not valid UTF-8");
  EXPECT_EQ(read_all(project_), before);
  EXPECT_EQ(run_cli("edit " + shq(project_) + " rename --fat-edge 0 --name 'l\xc3\xa4ufer' --quiet")
                .status,
            0);
  EXPECT_EQ(run_cli("edit " + shq(project_) + " show").status, 0);
}

TEST_F(CliProject, MetricsThatOverflowAreRefusedAtLoad) {
  const std::string report = (dir_ / "report").string();
  const std::string text = read_all(project_);
  const std::size_t h = text.find("\"height\": ");
  ASSERT_NE(h, std::string::npos);
  const std::string height = text.substr(h, text.find_first_of(",}", h) - h);
  for (const std::string& bad :
       {std::string("\"height\": 1e-21"), std::string("\"height\": 1e308")}) {
    SCOPED_TRACE(bad);
    std::ofstream(project_, std::ios::binary) << text;
    edit_project(height, bad);
    expect_one_line_error(run_cli("report " + shq(project_) + " -o " + shq(report) + " --quiet"), 1,
                          "metric.height");
    expect_one_line_error(run_cli("edit " + shq(project_) + " show"), 1, "metric.height");
  }
  std::ofstream(project_, std::ios::binary) << text;
  edit_project("\"window\": 10", "\"window\": 513");
  expect_one_line_error(run_cli("edit " + shq(project_) + " show"), 1, "metric.window");
  std::ofstream(project_, std::ios::binary) << text;
  edit_project("\"hubs\": 0", "\"hubs\": 1000");
  expect_one_line_error(run_cli("edit " + shq(project_) + " show"), 1, "build.hubs");
}

TEST_F(Cli, EndlessStreamsFoldersAndFifosAreRefused) {
  expect_one_line_error(run_cli("edit /dev/zero show"), 1, "not a regular file");
  expect_one_line_error(run_cli("report /dev/urandom -o " + shq((dir_ / "r").string())), 1,
                        "not a regular file");
  expect_one_line_error(run_cli("bench parse --file /dev/zero"), 1, "not a regular file");
  expect_one_line_error(run_cli("bench parse --file " + shq(dir_.string())), 1, "is a folder");
  expect_one_line_error(run_cli("info " + shq(dir_.string() + "/")), 1, "");
  const std::string fifo = (dir_ / "f.bvh").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_one_line_error(run_cli("info " + shq(fifo)), 1, "not a regular file");
  expect_one_line_error(run_cli("convert " + shq(tiny_) + " " + shq(fifo)), 1,
                        "not a regular file");
  // A device is no motion file either: its name picks no writer.
  expect_one_line_error(run_cli("convert " + shq(tiny_) + " /dev/full"), 1,
                        "the output's extension picks the format");
}

TEST_F(Cli, ResamplingIsBounded) {
  const std::string slow = (dir_ / "slow.bvh").string();
  std::ofstream(slow) << figure_bvh(61, "3600");
  expect_one_line_error(run_cli("info " + shq(slow) + " --fps 10000"), 1, "more than the limit");
  expect_one_line_error(run_cli("build " + shq(slow) + " --quiet"), 1, "more than the limit");
  const std::string fast = (dir_ / "fast.bvh").string();
  std::ofstream(fast) << figure_bvh(3, "1e-300");
  const CliRun r = run_cli("info " + shq(fast));
  expect_one_line_error(r, 1, "10000 fps");
  EXPECT_LT(r.err.size(), 300u) << r.err;
}

TEST_F(CliProject, OutputThatIsAnInputIsRefused) {
  const std::string before = read_all(clip0_);
  expect_one_line_error(run_cli("build " + shq(clip0_) + " -o " + shq(clip0_) + " --quiet"), 2,
                        "is the input");
  for (const char* flag : {"--csv", "--png"})
    expect_one_line_error(
        run_cli("distance " + shq(clip0_) + " " + flag + " " + shq(clip0_) + " --quiet"), 2,
        "is the input");
  expect_one_line_error(run_cli("convert " + shq(clip0_) + " " + shq(clip0_)), 2, "is the input");
  EXPECT_EQ(read_all(clip0_), before);
}

TEST_F(CliProject, WritesGoThroughSymlinksAndKeepTheMode) {
  // A project reached through a symlink from another folder: its clips are
  // found beside the real file, and a save replaces the target.
  fs::create_directories(dir_ / "sym");
  const std::string link = (dir_ / "sym/link.fgproj").string();
  fs::create_symlink(project_, link);
  ASSERT_EQ(::chmod(project_.c_str(), 0600), 0);
  const CliRun shown = run_cli("edit " + shq(link) + " show");
  ASSERT_EQ(shown.status, 0) << shown.err;
  ASSERT_EQ(run_cli("edit " + shq(link) + " rename --fat-edge 0 --name stride --quiet").status, 0);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(read_all(project_).find("stride"), std::string::npos);
  struct stat st;
  ASSERT_EQ(::stat(project_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  // A read-only target is not replaced.
  const std::string out = (dir_ / "ro.bvh").string();
  std::ofstream(out) << "keep";
  ASSERT_EQ(::chmod(out.c_str(), 0444), 0);
  expect_one_line_error(run_cli("convert " + shq(tiny_) + " " + shq(out)), 1, "read-only");
  EXPECT_EQ(read_all(out), "keep");
}

TEST_F(CliProject, StaleTemporaryFilesAreRemovedOnTheNextSave) {
  const std::string stale = project_ + ".tmp999999999";
  std::ofstream(stale) << "left by a killed save";
  ASSERT_EQ(run_cli("edit " + shq(project_) + " rename --fat-edge 0 --name w --quiet").status, 0);
  EXPECT_FALSE(fs::exists(stale));
}

TEST_F(Cli, RatesEqualWithinTheHeaderKeepEveryFrame) {
  for (const auto& [time, fps] : {std::pair{"0.0333333", "30"}, std::pair{".0083333", "120"}}) {
    SCOPED_TRACE(time);
    const std::string file = (dir_ / "r.bvh").string();
    std::ofstream(file) << figure_bvh(61, time);
    const CliRun r = run_cli("info --json " + shq(file) + " --fps " + fps);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("\"frames\": 61"), std::string::npos) << r.out;
    // Untouched: frame 60's root x is still 60 cm.
    const CliRun p = run_cli("positions --frame 60 --scale 0.01 " + shq(file) + " --fps " + fps);
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_NE(p.out.find("0.60000"), std::string::npos) << p.out;
  }
}

TEST_F(Cli, BadNumbersAreUsageErrors) {
  for (const char* opt : {"--fps 0", "--fps nan", "--fps -3", "--min-gap 8e7", "--min-gap nan",
                          "--pose-threshold nan", "--edge-threshold nan", "--pose-threshold inf",
                          "--source-fps 0", "--hubs 65"}) {
    SCOPED_TRACE(opt);
    EXPECT_EQ(run_cli("build " + shq(tiny_) + " " + opt).status, 2);
  }
  for (const char* opt : {"--pose-threshold nan", "--edge-threshold 0", "--hubs 1000"})
    EXPECT_EQ(run_cli("edit p.fgproj thresholds " + std::string(opt)).status, 2) << opt;
  EXPECT_EQ(run_cli("info " + shq(tiny_) + " --fps 0").status, 2);
  const CliRun seed = run_cli("generate-walk -o " + shq((dir_ / "g").string()) + " --seed -1");
  EXPECT_EQ(seed.status, 2);
  EXPECT_LT(seed.err.size(), 300u) << seed.err;  // no 309-digit range
  const CliRun hub = run_cli("edit p.fgproj remove-hub --hub -1");
  EXPECT_EQ(hub.status, 2);
  EXPECT_LT(hub.err.size(), 300u) << hub.err;
  EXPECT_EQ(run_cli("convert " + shq(tiny_) + " ''").status, 2);
}

// --threads on every command that computes on a worker pool: a whole number
// in 0..1024 (0 = all cores), anything else a usage error before any work.
TEST_F(Cli, BadThreadCountsAreUsageErrors) {
  const std::string out = shq((dir_ / "out").string());
  for (const std::string& command : std::vector<std::string>{
           "distance " + shq(tiny_), "build " + shq(tiny_) + " -o " + out,
           "report p.fgproj -o " + out, "demo --generated --out " + out,
           "bench distance --frames 64 --samples 100 --repeat 1", "bench build --mocap /no/such",
           "bench runtime a.fg", "edit p.fgproj show"})
    for (const char* value :
         {"-1", "abc", "100000", "1025", "99999999999999999999", "0x10", "''"}) {
      SCOPED_TRACE(command + " --threads " + value);
      const CliRun r = run_cli(command + " --threads " + value + " --quiet");
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_EQ(r.err.rfind("--threads: ", 0), 0u) << r.err;  // the message's first line
      EXPECT_LT(r.err.size(), 200u) << r.err;
    }
  // The ends of the range parse (the run then fails on the missing file).
  for (const char* value : {"0", "1024"})
    EXPECT_EQ(run_cli("distance /no/such.bvh --quiet --threads " + std::string(value)).status, 1);
}

// The thread count changes who computes, never what: a real clip's matrix
// as CSV and its built project, byte for byte, on 1, 2 and all cores.
TEST_F(Cli, ThreadCountNeverChangesTheOutput) {
  FG_REQUIRE_MOCAP();
  const std::string clip = shq(fg::test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh");
  auto contents = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  std::vector<std::string> csvs, projects, edits;
  for (const char* threads : {"1", "2", "0"}) {
    SCOPED_TRACE(threads);
    const fs::path csv = dir_ / (std::string("m") + threads + ".csv");
    const fs::path project = dir_ / (std::string("p") + threads + ".fgproj");
    const CliRun d = run_cli("distance " + clip + " --csv " + shq(csv.string()) + " --threads " +
                             threads + " --quiet");
    ASSERT_EQ(d.status, 0) << d.err;
    const CliRun b = run_cli("build " + clip + " -o " + shq(project.string()) + " --threads " +
                             threads + " --quiet");
    ASSERT_EQ(b.status, 0) << b.err;
    csvs.push_back(contents(csv));
    projects.push_back(contents(project));
    // An edit that rebuilds (new thresholds) on the same thread count.
    const fs::path edited = dir_ / (std::string("e") + threads + ".fgproj");
    fs::copy_file(project, edited);
    const CliRun e = run_cli("edit " + shq(edited.string()) + " --threads " + threads +
                             " --quiet thresholds --pose-threshold 0.06");
    ASSERT_EQ(e.status, 0) << e.err;
    edits.push_back(contents(edited));
  }
  EXPECT_NE(edits[0], projects[0]);  // the edit did change the project
  EXPECT_EQ(edits[1], edits[0]);
  EXPECT_EQ(edits[2], edits[0]);
  EXPECT_GT(csvs[0].size(), 1000000u);  // 1,120 rows of 1,120 values
  EXPECT_EQ(csvs[1], csvs[0]);
  EXPECT_EQ(csvs[2], csvs[0]);
  EXPECT_NE(projects[0].find("\"hubs\""), std::string::npos);
  EXPECT_EQ(projects[1], projects[0]);
  EXPECT_EQ(projects[2], projects[0]);
}

TEST_F(Cli, ClipReferencesHaveOneMeaning) {
  const std::string corpus = (dir_ / "walk").string();
  ASSERT_EQ(run_cli("generate-walk -o " + shq(corpus) + " --steps 8 --clips 2 --seed 4").status, 0);
  const std::string one = (dir_ / "1.bvh").string(), zero = (dir_ / "0.bvh").string();
  fs::copy_file(corpus + "/walk_4_0.bvh", one);
  fs::copy_file(corpus + "/walk_4_1.bvh", zero);
  expect_one_line_error(run_cli("build " + shq(one) + " " + shq(zero) + " --base 1:10 --quiet"), 1,
                        "is both clip index 1 and the stem of clip 0");
  fs::create_directories(dir_ / "b");
  const std::string same = (dir_ / "b/1.bvh").string();
  fs::copy_file(one, same);
  expect_one_line_error(run_cli("build " + shq(corpus + "/walk_4_0.bvh") + " " + shq(one) + " " +
                                shq(same) + " --base 1:10 --quiet"),
                        1, "");
  const std::string w0 = shq(corpus + "/walk_4_0.bvh"), w1 = shq(corpus + "/walk_4_1.bvh");
  expect_one_line_error(
      run_cli("build " + w0 + " " + w1 + " --base 0:10 --base walk_4_0:10 --quiet"), 1,
      "already a base");
  const CliRun ok = run_cli("build " + w0 + " " + w1 + " --base walk_4_1:10 --quiet --json");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("\"clip\": 1"), std::string::npos) << ok.out;
}

TEST_F(Cli, SmallMessagesSayWhatTheUserGave) {
  const std::string zero_time = (dir_ / "z.bvh").string();
  std::ofstream(zero_time) << figure_bvh(3, "0");
  // The library speaks of the parameter; the tool names its flag, and only
  // where the command has one.
  const CliRun info = run_cli("info " + shq(zero_time));
  expect_one_line_error(info, 1, "give the file's own rate (option --source-fps)");
  const CliRun bench = run_cli("bench parse --file " + shq(zero_time));
  expect_one_line_error(bench, 1, "give the file's own rate");
  EXPECT_EQ(bench.err.find("--"), std::string::npos) << bench.err;
  const std::string empty = (dir_ / "e.bvh").string();
  std::ofstream(empty) << figure_bvh(0, "0.0333333");
  expect_one_line_error(run_cli("positions --frame 0 " + shq(empty)), 1, "has no frames");
  // A huge file name is cut, not echoed whole.
  const CliRun r = run_cli("info " + shq("/no/" + std::string(20000, 'x') + ".bvh"));
  expect_one_line_error(r, 1, "message cut");
  EXPECT_LT(r.err.size(), 2200u);
}

// The catch-all in main: a throw no handler foresaw (here std::bad_alloc
// from a real allocation, under an address-space limit) is one line and
// exit 1, never an abort, and leaves no file behind.
TEST_F(Cli, OutOfMemoryIsOneLineAndLeavesNoFile) {
#ifdef FATGRAPH_SANITIZED
  GTEST_SKIP() << "sanitizers reserve terabytes of address space: a ulimit -v cannot apply";
#else
  const fs::path out = dir_ / "walks";
  // 100,000 steps are about 1.4 M frames, well over 1 GB; the process
  // itself needs about 30 MB.
  const CliRun r = run_cli("generate-walk -o " + shq(out.string()) + " --steps 100000 --clips 1",
                           "ulimit -v 250000; ");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err,
            "fatgraph: error: out of memory: the work needs more memory than this process may "
            "use\n");
  if (fs::exists(out))
    for (const auto& entry : fs::directory_iterator(out)) ADD_FAILURE() << "left " << entry.path();
#endif
}
}  // namespace
