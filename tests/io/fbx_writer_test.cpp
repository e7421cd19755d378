// The FBX writer (Assimp's exporter, FBX ASCII): round trips through our
// own reader on made and real motion, a rig with its own rest pose, what
// the file declares (units, axes, take, nodes), refusals and atomic saves.
#include "fatgraph/io/fbx_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/scene_reader.h"
#include "suite_folder.h"
#include "test_paths.h"
#include "written_motion.h"

namespace fg {
namespace {

namespace fs = std::filesystem;
using test::made_motion;
using test::worst_position_error;

#define FG_REQUIRE_FBX_WRITING()                                                 \
  do {                                                                           \
    if (!::fg::fbx_writing_supported())                                          \
      GTEST_SKIP() << "built without Assimp (FBX writing is refused): skipping"; \
  } while (0)

class FbxWriter : public test::SuiteFolder<FbxWriter> {
 public:
  static constexpr const char* kFolderPrefix = "fatgraph_fbx_test_";
};

using test::file_bytes;

// Writes `m`, reads it back through import_motion() and checks the format,
// frames, rate and every joint's and end site's place. Returns the worst
// position error in metres.
double round_trip(const Motion& m, const std::string& file) {
  SCOPED_TRACE(file);
  const Status saved = save_fbx(file, m);
  EXPECT_TRUE(saved) << saved.error().to_string();
  if (!saved) return INFINITY;
  auto back = import_motion(file);
  EXPECT_TRUE(back) << back.error().to_string();
  if (!back) return INFINITY;
  EXPECT_EQ(back->format, "fbx");
  // End sites read back as end sites: the height measured is the source's.
  EXPECT_NEAR(back->height_m, measure_height(m), 1e-4 * measure_height(m));
  EXPECT_EQ(back->motion.frame_count, m.frame_count);
  if (m.frame_count > 1) {
    EXPECT_NEAR(back->motion.fps(), m.fps(), 1e-6 * m.fps());
  }
  return worst_position_error(m, back->motion);
}

TEST_F(FbxWriter, RoundTripsAMadeMotionThroughOurReader) {
  FG_REQUIRE_FBX_WRITING();
  const double worst = round_trip(made_motion(), path("made.fbx"));
  std::cout << "made motion: worst joint error " << worst << " m\n";
  EXPECT_LT(worst, 2e-5);
  EXPECT_LT(round_trip(made_motion(1), path("one.fbx")), 2e-5);  // one frame is a clip too
}

// A rig with a rest pose of its own (as read from FBX or glTF): written in
// its zero-rotation pose, every joint lands where it did.
TEST_F(FbxWriter, ARigWithItsOwnRestPoseRoundTrips) {
  FG_REQUIRE_FBX_WRITING();
  Motion m = made_motion();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  m.skeleton.rest_rotations.clear();
  for (int j = 0; j < m.joint_count(); ++j)
    m.skeleton.rest_rotations.push_back(
        quat_from_axis_angle(normalize(Vec3{u(rng), u(rng), u(rng)}), 1.5f * u(rng)));
  EXPECT_LT(round_trip(m, path("rest.fbx")), 2e-5);
}

// Real capture: a CMU walk in full, and a thousand frames of the first
// take of other corpora (SNU's rigs, whose bones have their own axes).
TEST_F(FbxWriter, RoundTripsTheSharedMocap) {
  FG_REQUIRE_FBX_WRITING();
  FG_REQUIRE_MOCAP();
  const fs::path root = test::mocap_dir();
  std::vector<std::string> files{(root / "walk" / "cmu_cgspeed" / "144_03.bvh").string()};
  for (const char* corpus : {"walk/cmu69_snu_retarget", "kicks/snu_martial_arts"}) {
    const auto bvh = test::files_with_extension((root / corpus).string(), ".bvh");
    if (!bvh.empty()) files.push_back(bvh.front());
  }
  for (const std::string& file : files) {
    auto m = import_motion(file);
    ASSERT_TRUE(m) << m.error().to_string();
    Motion clip = file == files.front()
                      ? m->motion
                      : slice_frames(m->motion, 0, std::min(1000, m->motion.frame_count));
    clip.source = file;
    const double worst = round_trip(clip, path(fs::path(file).stem().string() + ".fbx"));
    std::cout << fs::path(file).filename().string() << ": " << clip.frame_count << " frames, "
              << clip.joint_count() << " joints, worst joint error " << worst
              << " m = " << worst / m->height_m << " of the height\n";
    EXPECT_LT(worst, 5e-5 * m->height_m);
  }
}

TEST_F(FbxWriter, DeclaresCentimetresYUpTheTakeAndEveryNode) {
  FG_REQUIRE_FBX_WRITING();
  const std::string file = path("declared.fbx");
  ASSERT_TRUE(save_fbx(file, made_motion()));
  const std::string text = file_bytes(file);
  EXPECT_EQ(text.rfind("; FBX 7.", 0), 0u) << text.substr(0, 40);  // ASCII
  for (const char* says :
       {"\"UnitScaleFactor\", \"double\", \"Number\", \"\", 1",
        "\"UpAxis\", \"int\", \"Integer\", \"\", 1", "AnimStack::made_take", "Model::Hips",
        "Model::Spine", "Model::Head", "Model::Leg", "Model::Head_end", "Model::Leg_end"})
    EXPECT_NE(text.find(says), std::string::npos) << says;
  // The root's translation is written in centimetres: 0.9 m up is 90.
  auto back = import_motion(file);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_NEAR(back->scale, 0.01, 1e-12);
}

TEST_F(FbxWriter, RefusesBadInputNamingTheFileAndLeavesNothing) {
  FG_REQUIRE_FBX_WRITING();
  const Motion good = made_motion(5);
  auto refused = [&](const std::string& file, const Motion& m, const std::string& says) -> Error {
    SCOPED_TRACE(file + ": " + says);
    const Status s = save_fbx(file, m);
    EXPECT_FALSE(s);
    if (s) return Error{};
    EXPECT_EQ(s.error().file, file);
    EXPECT_NE(s.error().message.find(says), std::string::npos) << s.error().to_string();
    EXPECT_FALSE(fs::exists(file));
    return s.error();
  };
  EXPECT_EQ(refused(path("a.glb"), good, "ends in .fbx").code, ErrorCode::kInvalidArgument);
  refused(path("a"), good, "ends in .fbx");
  Motion nan = good;
  nan.frame_rotations(2)[1].x = std::nanf("");
  refused(path("nan.fbx"), nan, "cannot write this motion");
  Motion none = good;
  none.resize(0);
  refused(path("none.fbx"), none, "no frames");
  EXPECT_EQ(refused(path("missing/out.fbx"), good, "").code, ErrorCode::kIo);
  // Past the joint-frames Assimp would hold in memory: refused before any
  // work (the frames need not even be valid).
  Motion huge = good;
  huge.resize(static_cast<int>(kMaxFbxJointFrames / good.joint_count() + 1));
  EXPECT_EQ(refused(path("huge.fbx"), huge, "more than FBX output takes").code,
            ErrorCode::kUnsupported);
  // A failed save keeps the file it would have replaced, and no temporary
  // file beside it.
  const std::string kept = path("kept.fbx");
  ASSERT_TRUE(save_fbx(kept, good));
  const std::string before = file_bytes(kept);
  EXPECT_FALSE(save_fbx(kept, nan));
  EXPECT_EQ(file_bytes(kept), before);
  for (const auto& e : fs::directory_iterator(dir()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(FbxWriter, ABuildWithoutAssimpRefusesSayingSo) {
  if (fbx_writing_supported()) GTEST_SKIP() << "this build writes FBX: nothing to refuse";
  const std::string file = path("absent.fbx");
  const Status s = save_fbx(file, made_motion(3));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(s.error().message.find("configured without Assimp"), std::string::npos);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace fg
