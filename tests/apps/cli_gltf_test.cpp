// glTF output on the command line: `convert` picks the writer by the
// output's extension, the files read back where the BVH's joints are, the
// Khronos validator finds no error in them, and what cannot be written is
// refused before any work. (`synth -o X.glb` is in cli_runtime_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"
#include "gltf_validator.h"

namespace fg::test {
namespace {

namespace fs = std::filesystem;

class CliGltf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("fatgraph_cli_gltf_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    ASSERT_EQ(
        run_cli("generate-walk -o " + shq(path("walk")) + " --steps 8 --clips 1 --seed 3").status,
        0);
    walk_ = new std::string((*dir_ / "walk" / "walk_3_0.bvh").string());
    ASSERT_TRUE(fs::exists(*walk_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete walk_;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  static fs::path* dir_;
  static std::string* walk_;
};
fs::path* CliGltf::dir_ = nullptr;
std::string* CliGltf::walk_ = nullptr;

// Joint name -> world position at `frame`, as `fatgraph positions` reads it.
std::map<std::string, std::array<double, 3>> positions(const std::string& file, int frame) {
  const CliRun p =
      run_cli("positions " + shq(file) + " --frame " + std::to_string(frame) + " --json");
  EXPECT_EQ(p.status, 0) << p.err;
  std::map<std::string, std::array<double, 3>> out;
  if (p.status != 0) return out;
  const nlohmann::json parsed = nlohmann::json::parse(p.out);
  for (const auto& j : parsed["joints"])
    out[j["name"]] = {j["position"][0], j["position"][1], j["position"][2]};
  return out;
}

bool scene_reading() {
  // `info` on one of our test scenes tells whether this build reads glTF.
  return run_cli("info " + shq(std::string(FATGRAPH_TEST_DATA_DIR) + "/scene/chain.glb")).status ==
         0;
}

TEST_F(CliGltf, ConvertWritesGltfThatReadsBackWhereTheBvhWas) {
  const std::vector<std::string> outputs{"walk.glb", "walk.gltf", "walk_skin.glb", "WALK.GLTF"};
  for (const std::string& name : outputs) {
    const bool skin = name.find("skin") != std::string::npos;
    const CliRun r =
        run_cli("convert " + shq(*walk_) + " " + shq(path(name)) + (skin ? " --skin" : ""));
    if (says_no_gltf_writer(r)) GTEST_SKIP() << "built without tinygltf: " << r.err;
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    ASSERT_TRUE(fs::exists(path(name)));
  }
  if (!scene_reading()) GTEST_SKIP() << "built without Assimp: glTF cannot be read back";
  const int frames = nlohmann::json::parse(run_cli("info --json " + shq(*walk_)).out)["frames"];
  for (const std::string& name : outputs) {
    SCOPED_TRACE(name);
    const CliRun info = run_cli("info --json " + shq(path(name)));
    ASSERT_EQ(info.status, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], frames);
    for (const int frame : {0, frames / 2, frames - 1}) {
      const auto a = positions(*walk_, frame), b = positions(path(name), frame);
      for (const auto& [joint, p] : a) {
        ASSERT_TRUE(b.count(joint)) << joint;
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.at(joint)[k], p[k], 1e-5) << joint;
      }
    }
  }
}

// FBX through Assimp's exporter (ASCII FBX, centimetres): read back, every
// joint is where the BVH put it.
TEST_F(CliGltf, ConvertWritesFbxThatReadsBackWhereTheBvhWas) {
  if (!scene_reading()) GTEST_SKIP() << "built without Assimp, which writes FBX: skipping";
  const CliRun r = run_cli("convert " + shq(*walk_) + " " + shq(path("walk.fbx")));
  ASSERT_EQ(r.status, 0) << r.err;
  const int frames = nlohmann::json::parse(run_cli("info --json " + shq(*walk_)).out)["frames"];
  const CliRun info = run_cli("info --json " + shq(path("walk.fbx")));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], frames);
  EXPECT_EQ(nlohmann::json::parse(info.out)["format"], "fbx");
  for (const int frame : {0, frames / 2, frames - 1}) {
    const auto a = positions(*walk_, frame), b = positions(path("walk.fbx"), frame);
    for (const auto& [joint, p] : a) {
      ASSERT_TRUE(b.count(joint)) << joint;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.at(joint)[k], p[k], 2e-5) << joint;
    }
  }
}

TEST_F(CliGltf, TheKhronosValidatorFindsNoErrors) {
  FG_REQUIRE_GLTF_VALIDATOR();
  for (const char* name : {"v.glb", "v_skin.glb", "v.gltf", "v_skin.gltf"}) {
    SCOPED_TRACE(name);
    const bool skin = std::string(name).find("skin") != std::string::npos;
    const CliRun r =
        run_cli("convert " + shq(*walk_) + " " + shq(path(name)) + (skin ? " --skin" : ""));
    if (says_no_gltf_writer(r)) GTEST_SKIP() << "built without tinygltf: " << r.err;
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json report = validate_gltf(path(name));
    ASSERT_FALSE(report.contains("failed")) << report.dump();
    std::cout << name << ": " << report["errors"] << " errors, " << report["warnings"]
              << " warnings, " << report["infos"] << " infos, " << report["hints"] << " hints\n";
    EXPECT_EQ(report["errors"], 0) << report.dump(1);
    // Warnings would mean a viewer may show it wrong: none are expected.
    EXPECT_EQ(report["warnings"], 0) << report.dump(1);
  }
  // The validator does fail a broken file: a glb cut short.
  const std::string cut = path("cut.glb");
  {
    std::ifstream in(path("v.glb"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_GT(validate_gltf(cut).value("errors", 0), 0);
}

TEST_F(CliGltf, WhatCannotBeWrittenIsRefusedBeforeAnyWork) {
  const struct {
    std::string args, says;
  } cases[] = {
      {shq(path("x.txt")),
       "the output's extension picks the format: .bvh, .fbx, .gltf or .glb, not '.txt'"},
      {shq(path("x.fbx")) + " --skin",
       "--skin adds a figure to glTF output (.gltf, .glb), not to FBX"},
      {shq(path("x.fbx")) + " --units mm", "FBX lengths are written in centimetres"},
      {shq(path("noext")), "not 'no extension'"},
      {shq(path("x.bvh")) + " --skin", "--skin adds a figure to glTF output"},
      {shq(path("x.glb")) + " --units cm", "glTF lengths are metres"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const CliRun r = run_cli("convert " + shq(*walk_) + " " + c.args);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  for (const char* name : {"x.txt", "noext", "x.bvh", "x.glb", "x.fbx"})
    EXPECT_FALSE(fs::exists(path(name)));
  // BVH keeps its units; metres are fine for glTF.
  EXPECT_EQ(run_cli("convert " + shq(*walk_) + " " + shq(path("cm.bvh")) + " --units cm").status,
            0);
  const CliRun metres = run_cli("convert " + shq(*walk_) + " " + shq(path("m.glb")) + " --units m");
  EXPECT_TRUE(metres.status == 0 || says_no_gltf_writer(metres)) << metres.err;
}

}  // namespace
}  // namespace fg::test
