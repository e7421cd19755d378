// build_project() (offline/build.h), the build `fatgraph build` runs, from
// files on disk: the synthetic walk gives its known answer, the project it
// returns saves and loads back to the same graph, progress is reported
// stage by stage, and bad requests are refused naming what is wrong.
#include "fatgraph/offline/build.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "blender_export.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/scene_reader.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/parameter_space.h"
#include "root_bone_take.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

class Build : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fg_build_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    for (int seed = 21; seed < 24; ++seed) {
      SyntheticWalkOptions o;
      o.steps = 16;
      o.seed = static_cast<std::uint64_t>(seed);
      auto walk = generate_synthetic_walk(o);
      ASSERT_TRUE(walk);
      files_.push_back((dir_ / ("walk_" + std::to_string(seed) + ".bvh")).string());
      ASSERT_TRUE(save_bvh(files_.back(), walk->motion));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::vector<std::string> files_;
};

TEST_F(Build, WalkFilesGiveOneHubAndOneFatEdgeAndAProjectThatLoadsBack) {
  BuildRequest request;
  request.files = files_;
  request.import.fps = 30.0;
  std::vector<std::string> stages;
  double last_load = -1.0;
  request.stage_progress = [&](std::string_view stage, double fraction) {
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
    if (stage == kStageLoad) last_load = fraction;
  };
  auto built = build_project(request);
  ASSERT_TRUE(built) << built.error().to_string();
  const Project& p = built->project;
  EXPECT_EQ(p.graph.hubs.size(), 1u);
  ASSERT_EQ(p.graph.fat_edges.size(), 1u);
  // 3 walks of 16 steps, 8 gait cycles each: the 7 whole ones between hub
  // frames of each walk, all but one at most.
  EXPECT_GE(p.graph.fat_edges[0].members.size(), 20u);
  ASSERT_EQ(p.clips.size(), 3u);
  ASSERT_EQ(built->clips.size(), 3u);
  ASSERT_EQ(built->mapping.size(), 3u);
  for (std::size_t c = 0; c < p.clips.size(); ++c) {
    EXPECT_TRUE(fs::path(p.clips[c].path).is_absolute());
    EXPECT_EQ(p.clips[c].frames, built->clips[c].frame_count);
  }
  EXPECT_EQ(p.pose_threshold, kDefaultPoseThreshold);
  EXPECT_TRUE(built->warnings.empty());  // the loop holds nearly all of the walk
  EXPECT_FALSE(static_cast<bool>(built->options.stage_progress));  // the caller's, not kept
  // Load and features first, then the graph builder's own stages.
  ASSERT_GE(stages.size(), 3u);
  EXPECT_EQ(stages[0], kStageLoad);
  EXPECT_EQ(stages[1], kStageFeatures);
  EXPECT_EQ(last_load, 1.0);

  const std::string saved = (dir_ / "walk.fgproj").string();
  ASSERT_TRUE(save_project(saved, p));
  auto loaded = load_project(saved);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->graph.hubs.size(), p.graph.hubs.size());
  EXPECT_EQ(loaded->graph.fat_edges[0].members.size(), p.graph.fat_edges[0].members.size());
  EXPECT_EQ(loaded->graph.edges.size(), p.graph.edges.size());
  // The general profile matches the feet's contacts, and a rebuild from the
  // saved project (an edit) does too.
  EXPECT_TRUE(p.match_contacts);
  EXPECT_TRUE(loaded->match_contacts);
  EXPECT_TRUE(graph_build_options(*loaded).match_contacts);
  EXPECT_TRUE(feature_options(*loaded).contacts);
  request.match_contacts = false;
  auto loose = build_project(request);
  ASSERT_TRUE(loose) << loose.error().to_string();
  EXPECT_FALSE(loose->project.match_contacts);
}

TEST_F(Build, ABaseYouChooseBecomesAHubAndBadRequestsAreRefused) {
  BuildRequest request;
  request.files = files_;
  request.import.fps = 30.0;
  request.bases = {"1:40"};
  auto built = build_project(request);
  ASSERT_TRUE(built) << built.error().to_string();
  ASSERT_FALSE(built->options.base_frames.empty());
  EXPECT_EQ(built->options.base_frames[0], built->features.clip_first(1) + 40);

  // A threshold so tight that no pose recurs: no loop worth playing, said so.
  BuildRequest tight = request;
  tight.bases = {};
  tight.pose_threshold = 1e-6;
  auto thin = build_project(tight);
  ASSERT_TRUE(thin) << thin.error().to_string();
  ASSERT_EQ(thin->warnings.size(), 1u);
  EXPECT_NE(thin->warnings[0].find("the largest loop a character can play holds"),
            std::string::npos)
      << thin->warnings[0];

  BuildRequest none;
  EXPECT_FALSE(build_project(none));
  request.bases = {"1:40", "1:40"};
  auto twice = build_project(request);
  ASSERT_FALSE(twice);
  EXPECT_EQ(twice.error().field, "base");
  EXPECT_NE(twice.error().message.find("already a base"), std::string::npos);
  request.bases = {"7:10"};
  auto nowhere = build_project(request);
  ASSERT_FALSE(nowhere);
  EXPECT_EQ(nowhere.error().field, "base");
  request.bases = {};
  request.files.push_back((dir_ / "missing.bvh").string());
  auto missing = build_project(request);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().to_string().find("missing.bvh"), std::string::npos);
}

// A build of CMU 16's five walks at 30 fps (the mirroring tests' corpus).
BuildRequest cmu16_walks() {
  BuildRequest request;
  request.files =
      test::files_with_extension(test::mocap_dir() + "/walk/cmu16_snu_retarget", ".bvh");
  request.import.fps = 30.0;
  return request;
}

// build --mirror on CMU 16's walks (turns both ways, few of them): every
// file's mirror image is a clip of its own after the files, the largest fat
// edge holds members of both sides, and the project saves, loads, imports
// and compiles with the mirrored clips named NAME~m.
TEST(BuildMirror, MirroredClipsJoinTheFatEdgesAndCompile) {
  FG_REQUIRE_MOCAP();
  BuildRequest request = cmu16_walks();
  ASSERT_EQ(request.files.size(), 5u);
  request.mirror = true;
  auto built = build_project(request);
  ASSERT_TRUE(built) << built.error().to_string();
  const Project& p = built->project;
  ASSERT_EQ(p.clips.size(), 10u);
  for (std::size_t c = 0; c < 10; ++c) {
    EXPECT_EQ(p.clips[c].mirrored, c >= 5);
    EXPECT_EQ(p.clips[c].path, p.clips[c % 5].path);
    EXPECT_EQ(clip_name(p.clips[c]).ends_with("~m"), c >= 5) << clip_name(p.clips[c]);
    EXPECT_EQ(built->clips[c].frame_count, built->clips[c % 5].frame_count);
  }
  ASSERT_FALSE(p.graph.fat_edges.empty());
  std::size_t largest = 0;
  for (std::size_t k = 1; k < p.graph.fat_edges.size(); ++k)
    if (p.graph.fat_edges[k].members.size() > p.graph.fat_edges[largest].members.size())
      largest = k;
  int original = 0, mirrored = 0;
  for (const int e : p.graph.fat_edges[largest].members)
    ++(p.graph.edges[static_cast<std::size_t>(e)].clip >= 5 ? mirrored : original);
  EXPECT_GE(original, 3);
  EXPECT_GE(mirrored, 3);

  const fs::path dir = fs::temp_directory_path() / ("fg_mirror_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string saved = (dir / "mirror.fgproj").string();
  ASSERT_TRUE(save_project(saved, p));
  auto loaded = load_project(saved);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  for (std::size_t c = 0; c < 10; ++c) EXPECT_EQ(loaded->clips[c].mirrored, c >= 5);
  // Imported again from the files: the same frames as the build mirrored.
  auto again = import_project_clip(*loaded, loaded->clips[6]);
  ASSERT_TRUE(again) << again.error().to_string();
  auto original_clip = import_project_clip(*loaded, loaded->clips[1]);
  ASSERT_TRUE(original_clip);
  ASSERT_EQ(again->frame_count, original_clip->frame_count);
  EXPECT_NE(again->rotations[40].x, original_clip->rotations[40].x);
  auto asset = compile_loaded_project(*loaded, saved);
  ASSERT_TRUE(asset) << asset.error().to_string();
  EXPECT_EQ(asset->clip_names()[6], clip_name(loaded->clips[6]));
  fs::remove_all(dir);
}

// The lateral reach of a locomotion space's reachable grid points (metres
// to the character's left, +X, and to its right).
struct LateralReach {
  double left = 0.0, right = 0.0;
};
LateralReach lateral_reach(const rt::Asset& a, const rt::ParameterSpace& space) {
  LateralReach r;
  for (int j = 0; j < space.grid; ++j)
    for (int i = 0; i < space.grid; ++i) {
      const rt::GridPoint& g =
          a.grid_points()[static_cast<std::size_t>(space.first_point + j * space.grid + i)];
      if (g.kind == 1) continue;
      const Vec3 x = rt::plane_to_position(space, g.reached);
      r.left = std::max(r.left, static_cast<double>(x.x));
      r.right = std::max(r.right, static_cast<double>(-x.x));
    }
  return r;
}

// build --mirror --mirror-hubs on CMU 16's walks: the hubs come in pairs,
// a hub and its mirror image (the same frame of the mirrored clip), with
// match sets that mirror each other frame for frame; every edge has its
// mirror image between the mirrored hubs, the two largest fat edges (a
// step from each hub to the other) mirror each other member for member,
// and each one's parameter space reaches as far to the left as the other
// reaches to the right. The project keeps the setting; without --mirror it
// is refused.
TEST(BuildMirror, MirroredHubsMakeTheGraphItsOwnMirrorImage) {
  FG_REQUIRE_MOCAP();
  BuildRequest request = cmu16_walks();
  ASSERT_EQ(request.files.size(), 5u);
  request.mirror_hubs = true;
  auto refused = build_project(request);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("--mirror"), std::string::npos) << refused.error().message;
  request.mirror = true;
  auto built = build_project(request);
  ASSERT_TRUE(built) << built.error().to_string();
  const Project& p = built->project;
  const PoseFeatures& f = built->features;
  EXPECT_TRUE(p.mirror_hubs);
  auto mirror = [&](int frame) {
    const int clip = f.clip_of(frame);
    return f.clip_first((clip + 5) % 10) + (frame - f.clip_first(clip));
  };
  const FatGraph& g = p.graph;
  ASSERT_GE(g.hubs.size(), 2u);
  std::vector<int> pair(g.hubs.size(), -1);
  for (std::size_t h = 0; h < g.hubs.size(); ++h) {
    for (std::size_t k = 0; k < g.hubs.size(); ++k)
      if (g.hubs[k].base == mirror(g.hubs[h].base)) pair[h] = static_cast<int>(k);
    ASSERT_GE(pair[h], 0) << "hub " << h << " has no mirror image";
    std::vector<int> mirrored;
    for (int m : g.hubs[h].matches) mirrored.push_back(mirror(m));
    std::sort(mirrored.begin(), mirrored.end());
    EXPECT_EQ(mirrored, g.hubs[static_cast<std::size_t>(pair[h])].matches) << "hub " << h;
  }
  auto mirror_edge = [&](int e) {
    const Edge& x = g.edges[static_cast<std::size_t>(e)];
    for (std::size_t k = 0; k < g.edges.size(); ++k) {
      const Edge& y = g.edges[k];
      if (y.first == mirror(x.first) && y.end == mirror(x.end - 1) + 1 &&
          y.from == pair[static_cast<std::size_t>(x.from)] &&
          y.to == pair[static_cast<std::size_t>(x.to)])
        return static_cast<int>(k);
    }
    return -1;
  };
  for (std::size_t e = 0; e < g.edges.size(); ++e)
    EXPECT_GE(mirror_edge(static_cast<int>(e)), 0) << "edge " << e << " has no mirror image";
  ASSERT_GE(g.fat_edges.size(), 2u);
  std::vector<int> mirrored_members;
  for (int e : g.fat_edges[0].members) mirrored_members.push_back(mirror_edge(e));
  std::sort(mirrored_members.begin(), mirrored_members.end());
  std::vector<int> second = g.fat_edges[1].members;
  std::sort(second.begin(), second.end());
  EXPECT_EQ(mirrored_members, second);
  EXPECT_EQ(g.fat_edges[1].from, pair[static_cast<std::size_t>(g.fat_edges[0].from)]);
  EXPECT_NE(g.fat_edges[0].from, g.fat_edges[0].to) << "a step from a hub to its mirror image";

  const fs::path dir = fs::temp_directory_path() / ("fg_mhubs_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string saved = (dir / "mirror_hubs.fgproj").string();
  ASSERT_TRUE(save_project(saved, p));
  auto loaded = load_project(saved);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_TRUE(loaded->mirror_hubs);
  EXPECT_EQ(graph_build_options(*loaded).mirror_clip.size(), 10u);
  auto asset = compile_loaded_project(*loaded, saved);
  ASSERT_TRUE(asset) << asset.error().to_string();
  fs::remove_all(dir);
  // The asset keeps the project's order of fat edges.
  const rt::ParameterSpace* a = rt::find_parameter_space(*asset, 0);
  const rt::ParameterSpace* b = rt::find_parameter_space(*asset, 1);
  ASSERT_TRUE(a && b);
  const LateralReach ra = lateral_reach(*asset, *a), rb = lateral_reach(*asset, *b);
  std::printf(
      "mirrored hubs, CMU 16: step A reaches %.3f m left, %.3f m right; its mirror "
      "image %.3f m left, %.3f m right\n",
      ra.left, ra.right, rb.left, rb.right);
  EXPECT_NEAR(ra.left, rb.right, 0.1 * std::max(ra.left, rb.right));
  EXPECT_NEAR(ra.right, rb.left, 0.1 * std::max(ra.right, rb.left));
}

// A rig without left/right pairs cannot be mirrored: the build says so,
// naming the file.
TEST_F(Build, MirrorRefusesARigWithoutSidesNamingTheFile) {
  Motion chain;
  chain.skeleton.add_joint("root", -1, {0.0f, 1.0f, 0.0f}, RotationOrder::kZYX, true);
  chain.skeleton.add_joint("neck", 0, {0.0f, 0.5f, 0.0f});
  chain.skeleton.add_joint("head", 1, {0.0f, 0.2f, 0.0f});
  chain.resize(40);
  const std::string file = (dir_ / "chain.bvh").string();
  ASSERT_TRUE(save_bvh(file, chain));
  BuildRequest request;
  request.files = {files_[0], file};
  request.import.fps = 30.0;
  request.mirror = true;
  auto built = build_project(request);
  ASSERT_FALSE(built);
  EXPECT_NE(built.error().message.find("cannot mirror"), std::string::npos)
      << built.error().to_string();
  EXPECT_NE(built.error().to_string().find("chain.bvh"), std::string::npos)
      << built.error().to_string();
  // The synthetic walk's own rig mirrors.
  request.files = {files_[0]};
  auto walk = build_project(request);
  ASSERT_TRUE(walk) << walk.error().to_string();
  EXPECT_EQ(walk->project.clips.size(), 2u);
}

// The folder's takes built at 30 fps with the defaults (and rest poses).
Result<BuiltProject> build_at_30_fps(const std::vector<std::string>& inputs,
                                     std::vector<std::string> rest_poses = {}) {
  BuildRequest r;
  r.files = inputs;
  r.import.fps = 30.0;
  r.rest_poses = std::move(rest_poses);
  return build_project(r);
}

// The same hubs (bases and matches), fat edges (members) and edge count.
void expect_same_graph(const FatGraph& a, const FatGraph& b) {
  ASSERT_EQ(a.hubs.size(), b.hubs.size());
  for (std::size_t h = 0; h < a.hubs.size(); ++h) {
    EXPECT_EQ(a.hubs[h].base, b.hubs[h].base);
    EXPECT_EQ(a.hubs[h].matches, b.hubs[h].matches);
  }
  ASSERT_EQ(a.fat_edges.size(), b.fat_edges.size());
  for (std::size_t k = 0; k < a.fat_edges.size(); ++k)
    EXPECT_EQ(a.fat_edges[k].members, b.fat_edges[k].members);
  EXPECT_EQ(a.edges.size(), b.edges.size());
}

// Issue 19: a corpus of a take on a root bone beside the other takes of its
// folder builds the same hubs and fat edges as the folder alone.
TEST(BuildRootBone, ATakeOnARootBoneBuildsAsTheFolderWithoutIt) {
  FG_REQUIRE_MOCAP();
  const std::string folder = test::mocap_dir() + "/walk/cmu16_snu_retarget";
  const std::vector<std::string> files = test::files_with_extension(folder, ".bvh");
  ASSERT_EQ(files.size(), 5u);
  auto original = read_bvh(files[1]);  // 16_24_1, a turning walk
  ASSERT_TRUE(original) << original.error().to_string();
  const Motion rooted = test::on_a_root_bone(*original);
  const fs::path dir = fs::temp_directory_path() / ("fg_root_bone_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> mixed = files;
  mixed[1] = (dir / (fs::path(files[1]).stem().string() + "_rooted.bvh")).string();
  ASSERT_TRUE(save_bvh(mixed[1], rooted));
  auto reread = read_bvh(mixed[1]);
  ASSERT_TRUE(reread) << reread.error().to_string();
  ASSERT_EQ(reread->skeleton.names[0], "RL_BoneRoot");      // the bone is in the file
  EXPECT_FALSE(reread->skeleton.has_position_channels[1]);  // the hips only turn
  auto alone = build_at_30_fps(files);
  auto with_root = build_at_30_fps(mixed);
  fs::remove_all(dir);
  ASSERT_TRUE(alone) << alone.error().to_string();
  ASSERT_TRUE(with_root) << with_root.error().to_string();
  expect_same_graph(alone->project.graph, with_root->project.graph);
}

// CMU 16's five walks beside Blender's exports of some of them (which needs
// the mocap, Blender and Assimp; each test skips without them).
class BuildSceneFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    FG_REQUIRE_MOCAP();
    FG_REQUIRE_BLENDER();
    if (!scene_files_supported()) GTEST_SKIP() << "built without Assimp";
    files = test::files_with_extension(test::mocap_dir() + "/walk/cmu16_snu_retarget", ".bvh");
    ASSERT_EQ(files.size(), 5u);
  }
  std::vector<std::string> files;
};

TEST_F(BuildSceneFiles, ACorpusOfBvhFbxAndGlbTakesBuildsAsTheBvhFolder) {
  // Two of the five takes as Blender writes them: an FBX (centimetres, its
  // own bone axes) and a glb. Their joints land where the BVH's do within
  // float noise, and mapping onto the character (the first take's BVH
  // skeleton) turns their rotations back into its axes.
  std::vector<std::string> mixed = files;
  for (std::size_t k : {std::size_t{1}, std::size_t{3}}) {
    auto take = import_motion(files[k]);
    ASSERT_TRUE(take) << take.error().to_string();
    const std::string stem = fs::path(files[k]).stem().string();
    auto exported =
        test::blender_export(files[k], take->scale, {stem + (k == 1 ? ".fbx" : ".glb")});
    ASSERT_TRUE(exported) << exported.error().to_string();
    mixed[k] = exported->front();
  }
  auto alone = build_at_30_fps(files);
  auto with_scenes = build_at_30_fps(mixed);
  ASSERT_TRUE(alone) << alone.error().to_string();
  ASSERT_TRUE(with_scenes) << with_scenes.error().to_string();
  expect_same_graph(alone->project.graph, with_scenes->project.graph);
  // The project names the scene takes' files, and the mapping was no copy.
  EXPECT_EQ(fs::path(with_scenes->project.clips[1].path).extension(), ".fbx");
  EXPECT_FALSE(with_scenes->mapping[1].identical);
}

TEST_F(BuildSceneFiles, AnFbxWithoutABindPoseTakesItsRestFromARestPoseFrame) {
  auto take = import_motion(files[2]);
  ASSERT_TRUE(take) << take.error().to_string();
  // An FBX of the armature alone: its nodes hold the first frame's pose, not
  // the rest; a second file of the rig holds the rest pose.
  const std::string stem = fs::path(files[2]).stem().string();
  auto exported =
      test::blender_export(files[2], take->scale, {stem + "-bare.fbx", stem + "-rest.fbx"});
  ASSERT_TRUE(exported) << exported.error().to_string();
  std::vector<std::string> mixed = files;
  mixed[2] = (*exported)[0];
  auto alone = build_at_30_fps(files);
  auto guessed = build_at_30_fps(mixed);
  auto told = build_at_30_fps(mixed, {(*exported)[1] + ":0"});
  ASSERT_TRUE(alone) << alone.error().to_string();
  ASSERT_TRUE(guessed) << guessed.error().to_string();
  ASSERT_TRUE(told) << told.error().to_string();
  const auto worst = [](const Motion& a, const Motion& b) {
    double w = 0.0;
    for (int f = 0; f < std::min(a.frame_count, b.frame_count); f += 5) {
      const std::vector<Vec3> pa = test::frame_positions(a, f), pb = test::frame_positions(b, f);
      for (std::size_t j = 0; j < pa.size(); ++j) w = std::max(w, double(length(pa[j] - pb[j])));
    }
    return w;
  };
  const double height = take->height_m;
  EXPECT_GT(worst(guessed->clips[2], alone->clips[2]), 0.1 * height);  // the first frame as rest
  EXPECT_LT(worst(told->clips[2], alone->clips[2]), 1e-3 * height);
  expect_same_graph(alone->project.graph, told->project.graph);
  ASSERT_EQ(told->project.rest_poses.size(), 1u);
  EXPECT_EQ(told->project.rest_poses[0].frame, 0);
  // The project file keeps it, and its clips import as built.
  const std::string saved = ::testing::TempDir() + "fg_rest_pose.fgproj";
  ASSERT_TRUE(save_project(saved, told->project));
  auto loaded = load_project(saved);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  ASSERT_EQ(loaded->rest_poses.size(), 1u);
  EXPECT_EQ(loaded->rest_poses[0].path, told->project.rest_poses[0].path);
  auto clips = import_project_clips(*loaded);
  ASSERT_TRUE(clips) << clips.error().to_string();
  EXPECT_LT(worst((*clips)[2], alone->clips[2]), 1e-3 * height);
  fs::remove(saved);

  // A rest pose of no rig in the project is refused, naming its file.
  auto stray = build_at_30_fps(files, {(*exported)[1] + ":0"});
  ASSERT_FALSE(stray);
  EXPECT_NE(stray.error().message.find("of no rig in the project"), std::string::npos)
      << stray.error().message;
}

}  // namespace
}  // namespace fg
