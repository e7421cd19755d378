// `fatgraph demo` without a display: it says so in one line and writes the
// headless outputs (project, asset, synthesized BVH, pictures).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"

namespace fg::test {
namespace {

namespace fs = std::filesystem;

// Width and height from a PNG's IHDR chunk; {0, 0} when not a PNG.
std::pair<int, int> png_size(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const unsigned char magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in || !std::equal(magic, magic + 8, h)) return {0, 0};
  auto be = [&](int at) {
    return (h[at] << 24) | (h[at + 1] << 16) | (h[at + 2] << 8) | h[at + 3];
  };
  return {be(16), be(20)};
}

TEST(CliDemo, GeneratedWithoutADisplayWritesTheHeadlessOutputs) {
  ::unsetenv("DISPLAY");  // children inherit: the demo sees no display
  ::unsetenv("WAYLAND_DISPLAY");
  const fs::path dir = fs::temp_directory_path() / ("fatgraph_demo_" + std::to_string(::getpid()));
  const CliRun r = run_cli("demo --generated --out " + shq(dir.string()) + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet
  EXPECT_NE(r.err.find("no display"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(fs::exists(dir / "walk" / ("walk_7_" + std::to_string(k) + ".bvh"))) << k;

  // The synthesized BVH opens as motion: 30 s at 30 fps.
  const CliRun info = run_cli("info --json " + shq((dir / "demo_synth.bvh").string()));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], 901);
  // The asset has the walk's parameter space.
  const CliRun param = run_cli("evaluate-param " + shq((dir / "demo.fg").string()) +
                               " --edge 0 --targets 20 --json");
  ASSERT_EQ(param.status, 0) << param.err;
  EXPECT_GT(nlohmann::json::parse(param.out)["inside"]["count"].get<int>(), 0) << param.out;
  // The project reopens.
  const CliRun show = run_cli("edit " + shq((dir / "demo.fgproj").string()) + " show");
  EXPECT_EQ(show.status, 0) << show.err;
  for (const char* png : {"timeline.png", "distance.png", "param.png"}) {
    const auto [w, h] = png_size(dir / png);
    EXPECT_GE(w, 200) << png;
    EXPECT_GE(h, 50) << png;
  }
  fs::remove_all(dir);
}

TEST(CliDemo, BadInputsAreOneLineErrors) {
  const CliRun missing = run_cli("demo /no/such/clip.bvh --out /tmp/fatgraph_demo_never --quiet");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("/no/such/clip.bvh"), std::string::npos) << missing.err;
  const CliRun both = run_cli("demo --generated a.bvh --quiet");
  EXPECT_EQ(both.status, 1);
  EXPECT_NE(both.err.find("not both"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace fg::test
