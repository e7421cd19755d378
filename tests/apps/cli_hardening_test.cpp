// Issue 20 as a user meets it on the command line: no output over an input,
// no hang, no NaN written as success, strict numbers and seeds, whole frame
// counts, and errors that come before the work.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::test {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void expect_one_line(const CliRun& r, int status, const std::string& needle) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("fatgraph: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

class CliHardening : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("fatgraph_cli_hard_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    ASSERT_EQ(
        run_cli("generate-walk -o " + shq(path("walk")) + " --steps 24 --clips 3 --seed 3").status,
        0);
    std::string clips;
    for (int c = 0; c < 3; ++c) clips += " " + shq(clip(c));
    const CliRun b = run_cli("build" + clips + " -o " + shq(path("w.fgproj")) + " --quiet");
    ASSERT_EQ(b.status, 0) << b.err;
    const CliRun c =
        run_cli("compile " + shq(path("w.fgproj")) + " -o " + shq(path("walk.fg")) + " --quiet");
    ASSERT_EQ(c.status, 0) << c.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  static std::string clip(int c) {
    return (*dir_ / "walk" / ("walk_3_" + std::to_string(c) + ".bvh")).string();
  }
  static std::string walk_fg() { return shq(path("walk.fg")); }
  static fs::path* dir_;
};
fs::path* CliHardening::dir_ = nullptr;

// Row 4 and "one output guard": a target that is an input, by identity.
TEST_F(CliHardening, NoCommandWritesOverItsInput) {
  const std::string asset_before = read_all(path("walk.fg"));
  const std::string project_before = read_all(path("w.fgproj"));
  const std::string clip_before = read_all(clip(0));
  std::ofstream(path("s.txt")) << "at 0 random-weights\n";
  fs::create_symlink(path("walk.fg"), path("link.fg"));
  fs::create_hard_link(path("walk.fg"), path("hard.fg"));
  for (const std::string& out : {path("walk.fg"), path("link.fg"), path("hard.fg")})
    expect_one_line(run_cli("synth " + walk_fg() + " -o " + shq(out)), 2, "is the input");
  expect_one_line(run_cli("synth " + walk_fg() + " --script " + shq(path("s.txt")) + " -o " +
                          shq(path("s.txt"))),
                  2, "is the input");
  // compile onto a source clip of its project, and onto the project.
  expect_one_line(run_cli("compile " + shq(path("w.fgproj")) + " -o " + shq(clip(0))), 2,
                  "is the input");
  expect_one_line(run_cli("compile " + shq(path("w.fgproj")) + " -o " + shq(path("w.fgproj"))), 2,
                  "is the input");
  for (const char* flag : {"--png", "--svg"}) {
    expect_one_line(run_cli("param " + shq(path("w.fgproj")) + " " + flag + " " +
                            shq(path("w.fgproj")) + " --quiet"),
                    2, "is the input");
    expect_one_line(
        run_cli("param " + shq(path("w.fgproj")) + " " + flag + " " + shq(clip(1)) + " --quiet"), 2,
        "is the input");
  }
  // report's pictures onto the project's clips (a folder holding them).
  fs::create_directories(path("rep"));
  fs::create_symlink(clip(2), path("rep/timeline.png"));
  expect_one_line(
      run_cli("report " + shq(path("w.fgproj")) + " -o " + shq(path("rep")) + " --quiet"), 2,
      "is the input");
  expect_one_line(run_cli("convert " + shq(clip(0)) + " " + shq(path("walk/../walk/walk_3_0.bvh"))),
                  2, "is the input");
  EXPECT_EQ(read_all(path("walk.fg")), asset_before);
  EXPECT_EQ(read_all(path("w.fgproj")), project_before);
  EXPECT_EQ(read_all(clip(0)), clip_before);
  EXPECT_EQ(read_all(path("s.txt")), "at 0 random-weights\n");
}

// Rows 9 and 10: NaN, infinities, hexadecimal and out-of-range seeds are
// usage errors (exit 2) naming the option, before any work.
TEST_F(CliHardening, NumbersAndSeedsAreStrict) {
  const std::string out = " -o " + shq(path("n.bvh"));
  for (const std::string& args :
       {"synth " + walk_fg() + " --seconds nan" + out,
        "synth " + walk_fg() + " --seconds inf" + out,
        "synth " + walk_fg() + " --seconds 0x10" + out,
        "synth " + walk_fg() + " --halflife nan" + out, "synth " + walk_fg() + " --seed -1" + out,
        "synth " + walk_fg() + " --seed 18446744073709551616" + out,
        "synth " + walk_fg() + " --seed 1e23" + out, "synth " + walk_fg() + " --seed 0x10" + out,
        "compile " + shq(path("w.fgproj")) + " --fps nan -o " + shq(path("n.fg")),
        "compile " + shq(path("w.fgproj")) + " --fps 0x1e -o " + shq(path("n.fg")),
        "bench runtime " + walk_fg() + " --seconds nan",
        "bench runtime " + walk_fg() + " --characters 0x10",
        "param " + shq(path("w.fgproj")) + " --time nan --quiet",
        "param " + shq(path("w.fgproj")) + " --seed -1 --quiet",
        // The library's own limits, not looser ones (issue 18): a pose
        // window past kMaxWindowFrames, an extrapolation bound past 1.
        "build " + shq(clip(0)) + " --window 513 -o " + shq(path("n.fgproj")),
        "distance " + shq(clip(0)) + " --window 513",
        "param " + shq(path("w.fgproj")) + " --extrapolate --bound 1.5 --quiet",
        "param " + shq(path("w.fgproj")) + " --samples 2 --quiet",
        "evaluate-param " + walk_fg() + " --seed -1"}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    // CLI11's form: "--option: expected ..." then "Run with --help ...".
    EXPECT_EQ(r.err.rfind("--", 0), 0u) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("expected"), std::string::npos) << args << "\n" << r.err;
    EXPECT_LT(r.err.size(), 300u) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(path("n.bvh")));
  EXPECT_FALSE(fs::exists(path("n.fg")));
  // Distinct seeds at the top of the range are taken as they are.
  const CliRun a = run_cli("synth " + walk_fg() + " --seconds 3 --seed 18446744073709551615 -o " +
                           shq(path("a.bvh")));
  ASSERT_EQ(a.status, 0) << a.err;
  const CliRun b = run_cli("synth " + walk_fg() + " --seconds 3 --seed 18446744073709551614 -o " +
                           shq(path("b.bvh")));
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(read_all(path("a.bvh")), read_all(path("b.bvh")));
}

// Row 8: 4.1 s at 30 fps is 124 frames, not 123.
TEST_F(CliHardening, FrameCountsAreNotOneShort) {
  for (const auto& [seconds, frames] :
       {std::pair{"4.1", 124}, std::pair{"0.7", 22}, std::pair{"10", 301}, std::pair{"2.05", 62}}) {
    const CliRun r = run_cli("synth " + walk_fg() + " --seconds " + seconds + " --json -o " +
                             shq(path("f.bvh")));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], frames) << seconds;
  }
}

// Row 3: threads that cannot start are an error, not a deadlock.
TEST_F(CliHardening, BenchRuntimeWithoutRoomForItsThreadsFailsInOneLine) {
#ifdef FATGRAPH_SANITIZED
  GTEST_SKIP() << "sanitizers reserve more address space than the limit leaves";
#endif
  const CliRun r =
      run_cli("bench runtime " + walk_fg() + " --characters 20 --seconds 0.1 --threads 600",
              "ulimit -v 1000000; timeout 120 ");
  expect_one_line(r, 1, "threads");
}

// Row 11: a picture that cannot be written leaves the project as it was.
TEST_F(CliHardening, ParamWritesThePictureBeforeTheProject) {
  ASSERT_TRUE(
      fs::copy_file(path("w.fgproj"), path("p.fgproj"), fs::copy_options::overwrite_existing));
  const std::string before = read_all(path("p.fgproj"));
  const CliRun r =
      run_cli("param " + shq(path("p.fgproj")) + " --grid 8 --samples 20 --png /dev/full --quiet");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(read_all(path("p.fgproj")), before);
}

// Row 13: an action naming no fat edge fails before any work, even after
// the end of the run.
TEST_F(CliHardening, UnknownActionsAreRefusedUpFront) {
  std::ofstream(path("late.txt")) << "at 0 random-weights\nat 20 action nosuch\n";
  expect_one_line(run_cli("synth " + walk_fg() + " --seconds 10 --script " + shq(path("late.txt")) +
                          " -o " + shq(path("late.bvh"))),
                  1, "late.txt:2: no fat edge named 'nosuch'");
  EXPECT_FALSE(fs::exists(path("late.bvh")));
}

// Rows 5, 6 and 15: crafted assets (checksum and length recomputed) are
// refused in one line by every command that loads them, and nothing is written.
TEST_F(CliHardening, CraftedAssetsAreRefusedInOneLine) {
  auto asset = rt::load_asset(path("walk.fg"));
  ASSERT_TRUE(asset) << asset.error().to_string();
  auto craft = [&](const std::string& name, auto change) {
    rt::AssetData a = asset->data();
    change(a);
    const std::vector<std::uint8_t> bytes = rt::serialize_asset(a);
    std::ofstream(path(name), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return shq(path(name));
  };
  const std::vector<std::pair<std::string, std::string>> crafted = {
      {craft("huge.fg",
             [](rt::AssetData& a) {
               for (std::size_t f = 0; f < a.roots.size(); ++f)
                 a.roots[f].x = f % 2 ? 3e38f : -3e38f;
             }),
       "root sample"},
      {craft("newline.fg", [](rt::AssetData& a) { a.skeleton.names[1] = "a\nb"; }), "joint 1"},
      {craft("long.fg", [](rt::AssetData& a) { a.skeleton.names[1] = std::string(300, 'n'); }),
       "256 bytes"},
      {craft("far.fg", [](rt::AssetData& a) { a.skeleton.offsets[1].x = 2e9f; }), "offset"}};
  for (const auto& [file, needle] : crafted) {
    expect_one_line(run_cli("synth " + file + " -o " + shq(path("c.bvh"))), 1, needle);
    expect_one_line(run_cli("evaluate-param " + file), 1, needle);
    expect_one_line(run_cli("bench runtime " + file + " --characters 2 --seconds 0.1"), 1, needle);
  }
  EXPECT_FALSE(fs::exists(path("c.bvh")));
}

// Row 12 and 15: a large file of zeros is no asset; missing or looping paths say which.
TEST_F(CliHardening, NonAssetsAndMissingFilesSayWhatTheyAre) {
  std::ofstream(path("z.fg")).close();
  std::error_code ec;
  fs::resize_file(path("z.fg"), 3900ull << 20, ec);
  // Under a 2 GB address-space cap (reading it whole would run out of
  // memory); sanitizers reserve terabytes of address space, so there the
  // cap cannot apply and only the message is checked.
#ifdef FATGRAPH_SANITIZED
  const std::string cap;
#else
  const std::string cap = "ulimit -v 2000000; ";
#endif
  if (!ec)
    expect_one_line(run_cli("synth " + shq(path("z.fg")) + " -o " + shq(path("z.bvh")), cap), 1,
                    "not a fatgraph asset");
  fs::remove(path("z.fg"));
  expect_one_line(run_cli("synth " + shq(path("nothing.fg")) + " -o " + shq(path("z.bvh"))), 1,
                  "No such file");
  fs::create_symlink(path("loop2.fg"), path("loop1.fg"));
  fs::create_symlink(path("loop1.fg"), path("loop2.fg"));
  expect_one_line(run_cli("synth " + shq(path("loop1.fg")) + " -o " + shq(path("z.bvh"))), 1,
                  "symbolic links");
  EXPECT_FALSE(fs::exists(path("z.bvh")));
}

}  // namespace
}  // namespace fg::test
