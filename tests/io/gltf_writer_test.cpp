// The glTF writer: what the file holds (read as JSON), round trips through
// our own reader (Assimp) on made and real motion, refusals, atomic saves,
// and Blender's importer placing every joint where our forward kinematics
// does. The Khronos validator runs on the CLI's output (cli_gltf_test.cpp).
#include "fatgraph/io/gltf_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "blender_export.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/scene_reader.h"
#include "suite_folder.h"
#include "test_paths.h"
#include "test_positions.h"
#include "written_motion.h"

namespace fg {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::made_motion;
using test::worst_position_error;

#define FG_REQUIRE_GLTF_ROUND_TRIP()                                                \
  do {                                                                              \
    if (!::fg::gltf_writing_supported())                                            \
      GTEST_SKIP() << "built without tinygltf (glTF writing is refused): skipping"; \
    if (!::fg::scene_files_supported())                                             \
      GTEST_SKIP() << "built without Assimp (glTF cannot be read back): skipping";  \
  } while (0)

class GltfWriter : public test::SuiteFolder<GltfWriter> {
 public:
  static constexpr const char* kFolderPrefix = "fatgraph_gltf_test_";
};

using test::file_bytes;

// The JSON of a .gltf, or of a .glb's first chunk (§4.4.3.1).
json gltf_json(const std::string& p) {
  const std::string bytes = file_bytes(p);
  if (bytes.compare(0, 4, "glTF") != 0) return json::parse(bytes);
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return json::parse(bytes.substr(20, length));
}

std::string base64_decode(const std::string& text) {
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xFF);
    }
  }
  return out;
}

// The floats of accessor `a` of a .gltf whose buffer is a data URI.
std::vector<float> accessor_floats(const json& g, int a) {
  const std::string uri = g["buffers"][0]["uri"];
  const std::string data = base64_decode(uri.substr(uri.find(',') + 1));
  const json& acc = g["accessors"][a];
  const json& view = g["bufferViews"][acc["bufferView"].get<int>()];
  const std::size_t offset = view.value("byteOffset", 0u) + acc.value("byteOffset", 0u);
  const std::map<std::string, std::size_t> width{
      {"SCALAR", 1}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
  std::vector<float> v(acc["count"].get<std::size_t>() * width.at(acc["type"]));
  std::memcpy(v.data(), data.data() + offset, v.size() * sizeof(float));
  return v;
}

// Writes `m` as .glb and .gltf, with and without the figure, reads each back
// through import_motion() and checks frames, rate and every joint's place.
// Returns the worst position error over the four files.
double round_trip(const Motion& m, const std::string& stem, const std::string& dir) {
  double worst = 0;
  for (const char* ext : {".glb", ".gltf"})
    for (const bool skin : {false, true}) {
      const std::string file = (fs::path(dir) / (stem + (skin ? "_skin" : "") + ext)).string();
      SCOPED_TRACE(file);
      const Status saved = save_gltf(file, m, {.skin = skin});
      EXPECT_TRUE(saved) << saved.error().to_string();
      if (!saved) continue;
      auto back = import_motion(file);
      EXPECT_TRUE(back) << back.error().to_string();
      if (!back) continue;
      EXPECT_EQ(back->format, "gltf");
      // End sites read back as end sites: the height measured is the source's.
      EXPECT_NEAR(back->height_m, measure_height(m), 1e-4 * measure_height(m));
      EXPECT_EQ(back->motion.frame_count, m.frame_count);
      EXPECT_NEAR(back->motion.fps(), m.fps(), 1e-6 * m.fps());
      const double e = worst_position_error(m, back->motion);
      EXPECT_LT(e, 1e-5);
      worst = std::max(worst, e);
    }
  return worst;
}

TEST_F(GltfWriter, RoundTripsAMadeMotionThroughOurReader) {
  FG_REQUIRE_GLTF_ROUND_TRIP();
  const double worst = round_trip(made_motion(), "made", dir().string());
  std::cout << "made motion: worst joint error " << worst << " m\n";
  // One frame is a clip too.
  EXPECT_LT(round_trip(made_motion(1), "one", dir().string()), 1e-5);
}

TEST_F(GltfWriter, RoundTripsTheTestScenes) {
  FG_REQUIRE_GLTF_ROUND_TRIP();
  for (const char* name : {"chain.gltf", "two_takes.gltf:run"}) {
    SCOPED_TRACE(name);
    auto m = import_motion((fs::path(test::test_data_dir()) / "scene" / name).string());
    ASSERT_TRUE(m) << m.error().to_string();
    EXPECT_LT(round_trip(m->motion, "scene", dir().string()), 1e-5);
  }
}

// Real capture: a CMU walk in full, and the first take of every other
// corpus (a thousand frames of it), each through all four kinds of file.
TEST_F(GltfWriter, RoundTripsTheSharedMocap) {
  FG_REQUIRE_GLTF_ROUND_TRIP();
  FG_REQUIRE_MOCAP();
  const fs::path root = test::mocap_dir();
  std::vector<std::string> files{(root / "walk" / "cmu_cgspeed" / "144_03.bvh").string()};
  for (const char* corpus :
       {"walk/cmu69_snu_retarget", "walk/cmu16_snu_retarget", "kicks/snu_martial_arts",
        "batting/snu_tennis", "misc/cmu_3dsmax_bvh11"}) {
    const auto bvh = test::files_with_extension((root / corpus).string(), ".bvh");
    if (!bvh.empty()) files.push_back(bvh.front());
  }
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    auto m = import_motion(file);
    ASSERT_TRUE(m) << m.error().to_string();
    Motion clip = file == files.front()
                      ? m->motion
                      : slice_frames(m->motion, 0, std::min(1000, m->motion.frame_count));
    clip.source = file;
    const double worst = round_trip(clip, fs::path(file).stem().string(), dir().string());
    std::cout << fs::path(file).filename().string() << ": " << clip.frame_count << " frames, "
              << clip.joint_count() << " joints, worst joint error " << worst << " m\n";
  }
}

TEST_F(GltfWriter, HoldsTheNodesAnimationAndSkinTheHeaderPromises) {
  if (!gltf_writing_supported()) GTEST_SKIP() << "built without tinygltf: skipping";
  const Motion m = made_motion();
  const std::string file = path("shape.gltf");
  ASSERT_TRUE(save_gltf(file, m, {.skin = true}));
  const json g = gltf_json(file);
  EXPECT_EQ(g["asset"]["version"], "2.0");
  EXPECT_EQ(g["scene"], 0);
  ASSERT_EQ(g["scenes"].size(), 1u);
  // Joints, then end sites, then the figure; the joints keep their offsets
  // and identity rotations.
  const json& nodes = g["nodes"];
  ASSERT_EQ(nodes.size(), 4u + 2u + 1u);
  EXPECT_EQ(g["scenes"][0]["nodes"], json::array({0, 6}));
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(nodes[j]["name"], m.skeleton.names[j]);
    for (int k = 0; k < 3; ++k)
      EXPECT_FLOAT_EQ(nodes[j]["translation"][k].get<float>(), (&m.skeleton.offsets[j].x)[k]);
    EXPECT_EQ(nodes[j]["rotation"], json::array({0.0, 0.0, 0.0, 1.0}));
  }
  EXPECT_EQ(nodes[0]["children"], json::array({1, 3}));
  EXPECT_EQ(nodes[2]["children"], json::array({4}));
  EXPECT_EQ(nodes[4]["name"], "Head_end");
  EXPECT_EQ(nodes[5]["name"], "Leg_end");
  EXPECT_EQ(nodes[6]["mesh"], 0);
  EXPECT_EQ(nodes[6]["skin"], 0);
  EXPECT_FALSE(nodes[6].contains("translation"));

  // One animation named after the source: rotations on every joint,
  // translations on the root and on Head (position channels).
  ASSERT_EQ(g["animations"].size(), 1u);
  const json& anim = g["animations"][0];
  EXPECT_EQ(anim["name"], "made_take");
  std::vector<std::pair<int, std::string>> targets;
  for (const json& c : anim["channels"])
    targets.emplace_back(c["target"]["node"].get<int>(), c["target"]["path"].get<std::string>());
  EXPECT_EQ(targets, (std::vector<std::pair<int, std::string>>{{0, "rotation"},
                                                               {0, "translation"},
                                                               {1, "rotation"},
                                                               {2, "rotation"},
                                                               {2, "translation"},
                                                               {3, "rotation"}}));
  const int input = anim["samplers"][0]["input"];
  for (const json& s : anim["samplers"]) {
    EXPECT_EQ(s.value("interpolation", "LINEAR"), "LINEAR");
    EXPECT_EQ(s["input"], input);  // one time input for all
  }
  const json& times = g["accessors"][input];
  EXPECT_EQ(times["count"], m.frame_count);
  EXPECT_EQ(times["min"][0], 0.0);
  EXPECT_FLOAT_EQ(times["max"][0].get<float>(), static_cast<float>(39.0 / 30.0));
  const std::vector<float> t = accessor_floats(g, input);
  for (int f = 0; f < m.frame_count; ++f) EXPECT_FLOAT_EQ(t[f], static_cast<float>(f / 30.0));

  // Rotations in (x, y, z, w), unit, each in the hemisphere of the one
  // before although the motion flips the sign every frame.
  const std::vector<float> q = accessor_floats(g, anim["samplers"][2]["output"]);  // Spine
  ASSERT_EQ(q.size(), 4u * m.frame_count);
  for (int f = 0; f < m.frame_count; ++f) {
    const Quat r = m.frame_rotations(f)[1];
    const float sign = f % 2 ? -1.0f : 1.0f;
    EXPECT_NEAR(q[4 * f + 0], sign * r.x, 1e-6f);
    EXPECT_NEAR(q[4 * f + 3], sign * r.w, 1e-6f);
    const float norm = std::sqrt(q[4 * f] * q[4 * f] + q[4 * f + 1] * q[4 * f + 1] +
                                 q[4 * f + 2] * q[4 * f + 2] + q[4 * f + 3] * q[4 * f + 3]);
    EXPECT_NEAR(norm, 1.0f, 1e-6f);
    if (f > 0) {
      float d = 0;
      for (int k = 0; k < 4; ++k) d += q[4 * f + k] * q[4 * (f - 1) + k];
      EXPECT_GT(d, 0.0f) << "frame " << f;
    }
  }

  // The figure: a prism per bone (3 joint-to-joint bones and 2 to end
  // sites), weight 1 on the bone's parent joint, the bounds on POSITION,
  // and a skin over the joints and end sites with translation-only
  // inverse bind matrices of the zero-rotation pose.
  const json& prim = g["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["mode"], 4);
  EXPECT_EQ(prim["material"], 0);
  const json& pos = g["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(pos["count"], 5 * 38);
  EXPECT_TRUE(pos.contains("min") && pos.contains("max"));
  for (const char* a : {"NORMAL", "JOINTS_0", "WEIGHTS_0"})
    EXPECT_TRUE(prim["attributes"].contains(a)) << a;
  EXPECT_EQ(g["accessors"][prim["indices"].get<int>()]["count"], 5 * 72);
  const std::vector<float> w = accessor_floats(g, prim["attributes"]["WEIGHTS_0"]);
  for (std::size_t v = 0; v < w.size(); v += 4) EXPECT_EQ(w[v], 1.0f);
  ASSERT_EQ(g["skins"].size(), 1u);
  EXPECT_EQ(g["skins"][0]["joints"], json::array({0, 1, 2, 3, 4, 5}));
  const std::vector<float> ibm = accessor_floats(g, g["skins"][0]["inverseBindMatrices"]);
  ASSERT_EQ(ibm.size(), 6u * 16u);
  // Head: 0.9 + 0.2 + 0.4 up, 0.01 + 0.05 forward.
  EXPECT_FLOAT_EQ(ibm[2 * 16 + 13], -1.5f);
  EXPECT_FLOAT_EQ(ibm[2 * 16 + 14], -0.06f);
  EXPECT_EQ(ibm[2 * 16 + 15], 1.0f);
  EXPECT_EQ(g["materials"].size(), 1u);

  // Without a skin: no figure at all.
  ASSERT_TRUE(save_gltf(path("bare.glb"), m));
  const json bare = gltf_json(path("bare.glb"));
  EXPECT_EQ(bare["nodes"].size(), 6u);
  EXPECT_FALSE(bare.contains("meshes") || bare.contains("skins") || bare.contains("materials"));
  EXPECT_EQ(file_bytes(path("bare.glb")).substr(0, 4), "glTF");
}

TEST_F(GltfWriter, NamesAreUtf8AndUniqueAndTheTakeHasADefaultName) {
  if (!gltf_writing_supported()) GTEST_SKIP() << "built without tinygltf: skipping";
  Motion m = made_motion(3);
  m.source.clear();
  m.skeleton.names[1] = "Sp\xFFine";  // not UTF-8
  m.skeleton.names[3] = "Head_end";   // what the head's end site would be called
  const std::string file = path("names.gltf");
  const Status s = save_gltf(file, m);
  ASSERT_TRUE(s) << s.error().to_string();
  const json g = gltf_json(file);
  EXPECT_EQ(g["animations"][0]["name"], "take");
  EXPECT_EQ(g["nodes"][1]["name"], "Sp\xEF\xBF\xBDine");
  EXPECT_EQ(g["nodes"][3]["name"], "Head_end");
  EXPECT_EQ(g["nodes"][4]["name"], "Head_end_2");
}

TEST_F(GltfWriter, RefusesBadInputNamingTheFileAndLeavesNothing) {
  if (!gltf_writing_supported()) GTEST_SKIP() << "built without tinygltf: skipping";
  const Motion good = made_motion(5);
  auto refused = [&](const std::string& file, const Motion& m, const std::string& says,
                     GltfWriteOptions o = {}) -> Error {
    SCOPED_TRACE(file + ": " + says);
    const Status s = save_gltf(file, m, o);
    EXPECT_FALSE(s);
    if (s) return Error{};
    EXPECT_EQ(s.error().file, file);
    EXPECT_NE(s.error().message.find(says), std::string::npos) << s.error().to_string();
    EXPECT_FALSE(fs::exists(file));
    return s.error();
  };
  EXPECT_EQ(refused(path("a.bvh"), good, "must end in .glb").code, ErrorCode::kInvalidArgument);
  refused(path("a"), good, "not 'no extension'");
  refused(path("a.gltf.txt"), good, "not '.txt'");

  Motion nan = good;
  nan.frame_rotations(2)[1].x = std::nanf("");
  refused(path("nan.glb"), nan, "cannot write this motion");
  Motion none = good;
  none.resize(0);
  refused(path("none.glb"), none, "no frames");
  Motion lone;
  lone.skeleton.add_joint("Root", -1, {0, 1, 0}, RotationOrder::kZYX, true);
  lone.resize(2);
  EXPECT_EQ(refused(path("lone.glb"), lone, "needs a bone", {.skin = true}).field, "skin");
  EXPECT_TRUE(save_gltf(path("lone.glb"), lone));  // fine without the figure
  // Key times that 32-bit floats cannot keep apart (here below the
  // smallest float step; a long clip at a high rate meets the same limit).
  Motion crowded = good;
  crowded.frame_time = 1e-45;
  refused(path("crowded.glb"), crowded, "falls on the time of the frame before it");

  // A folder that is not there: kIo, nothing created.
  const std::string missing = path("missing/out.glb");
  EXPECT_EQ(refused(missing, good, "").code, ErrorCode::kIo);

  // A failed save keeps the file it would have replaced, and leaves no
  // temporary file beside it.
  const std::string kept = path("kept.glb");
  ASSERT_TRUE(save_gltf(kept, good));
  const std::string before = file_bytes(kept);
  EXPECT_FALSE(save_gltf(kept, nan));
  EXPECT_EQ(file_bytes(kept), before);
  for (const auto& e : fs::directory_iterator(dir()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// A build configured without tinygltf refuses every glTF, saying what to
// install, and writes nothing (gltf_writer_absent.cpp).
TEST_F(GltfWriter, ABuildWithoutTinygltfRefusesSayingSo) {
  if (gltf_writing_supported()) GTEST_SKIP() << "this build writes glTF: nothing to refuse";
  const std::string file = path("absent.glb");
  const Status s = save_gltf(file, made_motion(3));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(s.error().file, file);
  EXPECT_NE(s.error().message.find("configured without tinygltf"), std::string::npos);
  EXPECT_FALSE(fs::exists(file));
}

// Blender's glTF importer (as users open our files) puts every joint where
// our forward kinematics of the source does, within 1e-3 of the
// character's height, with the figure (bones) and without (empties).
TEST_F(GltfWriter, BlenderImportsEveryJointWhereOurForwardKinematicsPutsIt) {
  FG_REQUIRE_BLENDER();
  if (!gltf_writing_supported()) GTEST_SKIP() << "built without tinygltf: skipping";
  Motion m = made_motion(60);
  double height = 1.6;
  if (!test::mocap_dir().empty()) {
    const std::string walk =
        (fs::path(test::mocap_dir()) / "walk" / "cmu_cgspeed" / "144_03.bvh").string();
    auto read = import_motion(walk);
    ASSERT_TRUE(read) << read.error().to_string();
    m = slice_frames(read->motion, 600, 900);  // 2.5 s of walking
    m.source = walk;
    height = read->height_m;
  }
  const std::string script =
      (fs::path(FATGRAPH_SOURCE_DIR) / "tests" / "gltf" / "blender_positions.py").string();
  constexpr int kEvery = 10;
  for (const bool skin : {true, false}) {
    SCOPED_TRACE(skin ? "skinned" : "unskinned");
    const std::string glb = path(skin ? "blender_skin.glb" : "blender.glb");
    const std::string out = glb + ".json", log = glb + ".log";
    ASSERT_TRUE(save_gltf(glb, m, {.skin = skin}));
    char fps[64];
    std::snprintf(fps, sizeof fps, "%.17g", m.fps());
    const std::string command = "'" + test::blender_program() +
                                "' -b --factory-startup --python-exit-code 1 --python '" + script +
                                "' -- '" + glb + "' " + fps + " " + std::to_string(kEvery) + " '" +
                                out + "' >'" + log + "' 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << file_bytes(log);
    const json b = json::parse(file_bytes(out));
    const json& frames = b["frames"];
    ASSERT_EQ(frames.size(), static_cast<std::size_t>((m.frame_count - 1) / kEvery + 1))
        << "Blender's frame range: " << b.dump().substr(0, 200);
    double worst = 0;
    int compared = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const int f = frames[k];
      // The joints, then the end sites as their "<joint>_end" nodes.
      std::vector<Transform> g(static_cast<std::size_t>(m.joint_count()));
      forward_kinematics(m, f, g);
      std::vector<std::pair<std::string, Vec3>> expected;
      for (int j = 0; j < m.joint_count(); ++j)
        expected.emplace_back(m.skeleton.names[static_cast<std::size_t>(j)],
                              g[static_cast<std::size_t>(j)].translation);
      std::vector<Vec3> ends(m.skeleton.end_sites.size());
      end_site_positions(m.skeleton, g, ends);
      for (std::size_t e = 0; e < ends.size(); ++e)
        expected.emplace_back(
            m.skeleton.names[static_cast<std::size_t>(m.skeleton.end_sites[e].joint)] + "_end",
            ends[e]);
      for (const auto& [name, p] : expected) {
        const auto it = b["joints"].find(name);
        ASSERT_NE(it, b["joints"].end()) << "Blender has no joint " << name;
        const json& at = (*it)[k];
        const Vec3 q{at[0].get<float>(), at[1].get<float>(), at[2].get<float>()};
        worst = std::max(worst, static_cast<double>(length(q - p)));
        ++compared;
      }
    }
    std::cout << (skin ? "skinned" : "unskinned") << " glb in Blender: " << compared
              << " joint positions, worst " << worst << " m = " << worst / height
              << " of the height " << height << " m\n";
    EXPECT_LT(worst, 1e-3 * height);
  }
}

}  // namespace
}  // namespace fg
