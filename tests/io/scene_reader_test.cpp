// The scene reader (FBX, glTF, Collada through Assimp): small files of our
// own with known answers and defects (tests/data/scene, made by
// make_scenes.py), and Blender's exports of the shared BVH corpora, whose
// joints must land where the BVH's do.
#include "fatgraph/io/scene_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "blender_export.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/motion_files.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

std::string scene_file(const std::string& name) {
  return (fs::path(test::test_data_dir()) / "scene" / name).string();
}

#define FG_REQUIRE_ASSIMP()                                                       \
  do {                                                                            \
    if (!::fg::scene_files_supported())                                           \
      GTEST_SKIP() << "built without Assimp (scene files are refused): skipping"; \
  } while (0)

TEST(SceneReader, ReadsAKeyedChainWithItsArmatureScaleAndKeyRate) {
  FG_REQUIRE_ASSIMP();
  for (const char* name : {"chain.gltf", "chain.glb"}) {
    SCOPED_TRACE(name);
    auto m = import_motion(scene_file(name));
    ASSERT_TRUE(m) << m.error().to_string();
    EXPECT_EQ(m->format, "gltf");
    EXPECT_EQ(m->take, "walk");
    const Motion& motion = m->motion;
    // The constant "Armature" node above the hips is folded away.
    ASSERT_EQ(motion.skeleton.names, (std::vector<std::string>{"Hips", "Spine", "Head"}));
    EXPECT_EQ(motion.frame_count, 4);
    EXPECT_DOUBLE_EQ(motion.fps(), 10.0);  // keys 0.1 s apart
    EXPECT_DOUBLE_EQ(m->scale, 1.0);       // glTF is metres
    // The armature's uniform scale 2 doubles every offset below it.
    EXPECT_NEAR(motion.skeleton.offsets[1].y, 0.5f, 1e-6f);
    EXPECT_TRUE(motion.skeleton.has_position_channels[0]);
    EXPECT_FALSE(motion.skeleton.has_position_channels[1]);
    // Frame 3: hips at 2 * (0.3, 0.5, 0) turned 90 degrees about Y, the
    // spine bent 30 degrees about X: the head ends 0.5 m along the bent
    // spine, turned with the hips.
    const std::vector<Vec3> p = test::frame_positions(motion, 3);
    EXPECT_NEAR(p[0].x, 0.6f, 1e-5f);
    EXPECT_NEAR(p[0].y, 1.0f, 1e-5f);
    EXPECT_NEAR(p[1].y, 1.5f, 1e-5f);
    EXPECT_NEAR(p[2].x, 0.6f + 0.5f * std::sin(0.5236f), 1e-5f);
    EXPECT_NEAR(p[2].y, 1.5f + 0.5f * std::cos(0.5236f), 1e-5f);
    EXPECT_NEAR(p[2].z, 0.0f, 1e-5f);
    // Between keys: frame 1 is the 0.1 s key exactly.
    EXPECT_NEAR(test::frame_positions(motion, 1)[0].x, 0.2f, 1e-5f);
  }
}

TEST(SceneReader, EveryTakeIsAClipNamedFileColonTake) {
  FG_REQUIRE_ASSIMP();
  const std::string file = scene_file("two_takes.gltf");
  auto takes = list_scene_takes(file);
  ASSERT_TRUE(takes) << takes.error().to_string();
  EXPECT_EQ(*takes, (std::vector<std::string>{"walk", "run"}));

  // A file of several takes is one input per take.
  EXPECT_EQ(expand_motion_inputs({file}),
            (std::vector<std::string>{file + ":walk", file + ":run"}));
  EXPECT_EQ(motion_input_name(file + ":run"), "two_takes:run");
  const MotionInput in = split_motion_input(file + ":run");
  EXPECT_EQ(in.file, file);
  EXPECT_EQ(in.take, "run");
  EXPECT_EQ(split_motion_input("a/b:c.bvh").file, "a/b:c.bvh");  // no scene extension: all file
  EXPECT_EQ(split_motion_input("x.FBX:Take 001").take, "Take 001");

  auto run = import_motion(file + ":run");
  ASSERT_TRUE(run) << run.error().to_string();
  EXPECT_EQ(run->take, "run");
  EXPECT_EQ(run->motion.frame_count, 3);
  ImportOptions by_option;
  by_option.take = "walk";
  auto walk = import_motion(file, by_option);
  ASSERT_TRUE(walk) << walk.error().to_string();
  EXPECT_EQ(walk->motion.frame_count, 4);

  auto neither = import_motion(file);
  ASSERT_FALSE(neither);
  EXPECT_EQ(neither.error().file, file);
  EXPECT_EQ(neither.error().field, "take");
  EXPECT_NE(neither.error().message.find("'walk', 'run'"), std::string::npos)
      << neither.error().message;
  auto unknown = import_motion(file + ":jump");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("no take 'jump'"), std::string::npos);
}

TEST(SceneReader, RefusesBrokenFilesNamingTheFileAndTheDefect) {
  FG_REQUIRE_ASSIMP();
  const struct {
    const char* file;
    const char* says;
  } cases[] = {
      {"mesh_only.gltf", "holds no animation"},
      {"one_node.gltf", "animates one node ('Lonely'), not a skeleton"},
      {"uneven_scale.gltf", "scale it unevenly"},
      {"backwards_time.gltf", "not in time order"},
      {"nan_key.gltf", "not finite"},
      {"truncated.glb", "is refused as a glTF file: its header says"},
      {"garbage.fbx", "is refused as an FBX file: a record at byte 27 says it ends"},
      {"empty.fbx", "is empty"},
      {"obj_named_fbx.fbx", "does not begin as an FBX file does"},
      {"missing.glb", "does not exist"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    auto m = import_motion(scene_file(c.file));
    ASSERT_FALSE(m);
    EXPECT_EQ(m.error().file, scene_file(c.file));
    EXPECT_NE(m.error().message.find(c.says), std::string::npos) << m.error().message;
    // The parser's own words, when quoted, stay printable and on one line.
    for (char ch : m.error().message) EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << m.error().message;
  }
}

// The first (smallest) BVH file of every folder of the shared corpora.
std::vector<std::string> one_bvh_per_corpus() {
  std::vector<std::string> out;
  const std::string root = test::mocap_dir();
  if (root.empty()) return out;
  std::vector<std::string> all = test::files_with_extension(root, ".bvh");
  std::vector<fs::path> seen;
  for (const std::string& f : all) {
    const fs::path folder = fs::path(f).parent_path();
    const auto same = [&](const std::string& o) { return fs::path(o).parent_path() == folder; };
    if (std::find(seen.begin(), seen.end(), folder) != seen.end()) continue;
    seen.push_back(folder);
    std::string smallest = f;
    for (const std::string& o : all)
      if (same(o) && fs::file_size(o) < fs::file_size(smallest)) smallest = o;
    out.push_back(smallest);
  }
  return out;
}

// Our FK of each exported file against our FK of the BVH, joint by joint,
// at every 10th frame: the largest distance over the BVH's height.
void expect_same_positions(const std::string& bvh, const std::vector<std::string>& kinds) {
  auto source = import_motion(bvh);
  ASSERT_TRUE(source) << source.error().to_string();
  auto exported = test::blender_export(bvh, source->scale, kinds);
  ASSERT_TRUE(exported) << exported.error().to_string();
  const Motion& a = source->motion;
  for (const std::string& file : *exported) {
    SCOPED_TRACE(file);
    auto read = import_motion(file);
    ASSERT_TRUE(read) << read.error().to_string();
    const Motion& b = read->motion;
    EXPECT_EQ(b.frame_count, a.frame_count);
    EXPECT_NEAR(b.fps(), a.fps(), 1e-6 * a.fps());
    // Blender keeps every joint, by name.
    EXPECT_EQ(b.joint_count(), a.joint_count());
    std::vector<int> to_a(b.joint_count(), -1);
    for (int j = 0; j < b.joint_count(); ++j) {
      const auto k = a.skeleton.find(b.skeleton.names[j]);
      ASSERT_TRUE(k) << "joint " << b.skeleton.names[j] << " is not in the BVH";
      to_a[j] = *k;
    }
    // Its FBX export writes each End Site as a leaf bone "<joint>_end",
    // which reads back as an end site (its glTF export writes none).
    const bool ends = fs::path(file).extension() == ".fbx";
    std::vector<std::size_t> end_in_a;  // per end site of b, a's under the same joint
    if (ends) {
      ASSERT_EQ(b.skeleton.end_sites.size(), a.skeleton.end_sites.size());
      for (const EndSite& e : b.skeleton.end_sites) {
        const std::string& joint = b.skeleton.names[static_cast<std::size_t>(e.joint)];
        std::size_t k = 0;
        while (k < a.skeleton.end_sites.size() &&
               a.skeleton.names[static_cast<std::size_t>(a.skeleton.end_sites[k].joint)] != joint)
          ++k;
        ASSERT_LT(k, a.skeleton.end_sites.size()) << "no end site under " << joint << " in the BVH";
        end_in_a.push_back(k);
      }
      EXPECT_NEAR(read->height_m, source->height_m, 1e-3 * source->height_m);
    }
    double worst = 0.0;
    std::vector<Transform> ga(static_cast<std::size_t>(a.joint_count())),
        gb(static_cast<std::size_t>(b.joint_count()));
    std::vector<Vec3> ea(a.skeleton.end_sites.size()), eb(b.skeleton.end_sites.size());
    for (int f = 0; f < std::min(a.frame_count, b.frame_count); f += 10) {
      forward_kinematics(a, f, ga);
      forward_kinematics(b, f, gb);
      for (int j = 0; j < b.joint_count(); ++j)
        worst = std::max(worst, double(length(gb[static_cast<std::size_t>(j)].translation -
                                              ga[static_cast<std::size_t>(to_a[j])].translation)));
      if (!ends) continue;
      end_site_positions(a.skeleton, ga, ea);
      end_site_positions(b.skeleton, gb, eb);
      for (std::size_t e = 0; e < eb.size(); ++e)
        worst = std::max(worst, double(length(eb[e] - ea[end_in_a[e]])));
    }
    EXPECT_LE(worst, 1e-3 * source->height_m)
        << "worst joint " << worst << " m, height " << source->height_m << " m";
    ::testing::Test::RecordProperty("worst_over_height_" + fs::path(file).filename().string(),
                                    std::to_string(worst / source->height_m));
  }
}

class BlenderExport : public ::testing::TestWithParam<int> {};

TEST_P(BlenderExport, FbxAndGlbOfEachCorpusGiveTheBvhsJointPositions) {
  FG_REQUIRE_MOCAP();
  FG_REQUIRE_BLENDER();
  FG_REQUIRE_ASSIMP();
  const std::vector<std::string> files = one_bvh_per_corpus();
  if (GetParam() >= static_cast<int>(files.size())) GTEST_SKIP() << "fewer corpora";
  const std::string& bvh = files[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(bvh);
  const std::string stem = fs::path(bvh).stem().string();
  expect_same_positions(bvh, {stem + ".fbx", stem + ".glb"});
}

// One parameter per shared BVH folder (nine today; more skip).
INSTANTIATE_TEST_SUITE_P(Corpora, BlenderExport, ::testing::Range(0, 12));

TEST(BlenderExportAxes, ZUpMetreAndMeshlessFbxAndEmbeddedGltfReadTheSame) {
  FG_REQUIRE_MOCAP();
  FG_REQUIRE_BLENDER();
  FG_REQUIRE_ASSIMP();
  const std::vector<std::string> files = one_bvh_per_corpus();
  const auto walk = std::find_if(files.begin(), files.end(), [](const std::string& f) {
    return f.find("cmu16_snu_retarget") != std::string::npos;
  });
  if (walk == files.end()) GTEST_SKIP() << "no walk/cmu16_snu_retarget";
  expect_same_positions(*walk, {"w-zup.fbx", "w-m.fbx", "w-bare.fbx", "w.gltf"});
}

}  // namespace
}  // namespace fg
