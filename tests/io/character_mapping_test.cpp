// Clips of several performers mapped onto one character skeleton: real
// HDM05 actors of one topology and other proportions, a static root above
// the same body, clips of another topology refused, and joint-name maps.
#include "fatgraph/io/character_mapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "static_root_bvh.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

Motion import_or_fail(const std::string& relative) {
  ImportOptions o;
  o.fps = 30.0;
  auto m = import_motion(test::mocap_dir() + "/" + relative, o);
  EXPECT_TRUE(m) << m.error().to_string();
  return m ? std::move(m->motion) : Motion{};
}

std::vector<Vec3> positions(const Motion& m, int f) { return test::frame_positions(m, f); }

double distance(Vec3 a, Vec3 b) { return length(a - b); }

// Hip to ankle over both legs, measured on the zero-rotation pose by forward
// kinematics (HDM05's rest legs are straight), independently of
// leg_length()'s bone sums.
double rest_leg_length(const Skeleton& s) {
  Motion rest;
  rest.skeleton = s;
  rest.resize(1);
  const std::vector<Vec3> p = positions(rest, 0);
  double sum = 0.0;
  for (const char* side : {"l", "r"}) {
    const int hip = *s.find(std::string(side) + "femur");
    const int knee = *s.find(std::string(side) + "tibia");
    const int ankle = *s.find(std::string(side) + "foot");
    sum += distance(p[static_cast<std::size_t>(hip)], p[static_cast<std::size_t>(knee)]) +
           distance(p[static_cast<std::size_t>(knee)], p[static_cast<std::size_t>(ankle)]);
  }
  return sum;
}

double lowest_ankle(const Motion& m) {
  const int l = *m.skeleton.find("lfoot"), r = *m.skeleton.find("rfoot");
  double low = 1e9;
  for (int f = 0; f < m.frame_count; ++f) {
    const std::vector<Vec3> p = positions(m, f);
    low = std::min(
        {low, double(p[static_cast<std::size_t>(l)].y), double(p[static_cast<std::size_t>(r)].y)});
  }
  return low;
}

// Actor bk's sneaking mapped onto actor dg's skeleton: the same 31 ASF
// bones, other bone lengths.
TEST(PerformerMapping, RotationsKeptRootScaledByLegRatioPositionsConsistent) {
  FG_REQUIRE_MOCAP();
  const Motion character_clip = import_or_fail("sneak/hdm05/HDM_dg_sneak2StepsLStart_007_120.amc");
  const Motion clip = import_or_fail("sneak/hdm05/HDM_bk_sneak2StepsLStart_004_120.amc");
  ASSERT_GT(clip.frame_count, 0);
  const Skeleton character = character_skeleton(character_clip);
  ASSERT_EQ(character.joint_count(), clip.joint_count());

  const double expected_scale = rest_leg_length(character) / rest_leg_length(clip.skeleton);
  // Different enough that an unscaled root would show (several cm of leg).
  ASSERT_GT(std::fabs(rest_leg_length(character) - rest_leg_length(clip.skeleton)), 0.04);

  auto mapped = map_onto_character(clip, character);
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  const Motion& m = mapped->motion;
  EXPECT_FALSE(mapped->report.identical);
  EXPECT_TRUE(mapped->report.missing.empty());
  EXPECT_TRUE(mapped->report.dropped.empty());
  EXPECT_NEAR(mapped->report.root_scale, expected_scale, 1e-5);
  EXPECT_EQ(m.skeleton.names, character.names);
  ASSERT_EQ(m.frame_count, clip.frame_count);

  double worst_root = 0.0, worst_bone = 0.0;
  for (int f = 0; f < m.frame_count; ++f) {
    // Local rotations exactly as recorded.
    for (int j = 0; j < m.joint_count(); ++j) {
      const Quat a = m.frame_rotations(f)[static_cast<std::size_t>(j)];
      const Quat b = clip.frame_rotations(f)[static_cast<std::size_t>(j)];
      ASSERT_TRUE(a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z) << f << " " << j;
    }
    // Root translation scaled by the leg ratio.
    const Vec3 t = m.root_translation(f), u = clip.root_translation(f) * float(expected_scale);
    worst_root = std::max(worst_root, distance(t, u));
    // Every bone in the world has the character's length.
    const std::vector<Vec3> p = positions(m, f);
    for (int j = 1; j < m.joint_count(); ++j)
      worst_bone = std::max(
          worst_bone,
          std::fabs(
              distance(
                  p[static_cast<std::size_t>(j)],
                  p[static_cast<std::size_t>(m.skeleton.parents[static_cast<std::size_t>(j)])]) -
              double(length(character.offsets[static_cast<std::size_t>(j)]))));
  }
  EXPECT_LT(worst_root, 1e-4);
  EXPECT_LT(worst_bone, 1e-4);
  // The feet stay on the floor: the lowest ankle height scales with the
  // body (an unscaled root would sink or lift them by the leg difference).
  const double raw_low = lowest_ankle(clip), mapped_low = lowest_ankle(m);
  EXPECT_NEAR(mapped_low, raw_low * expected_scale, 0.015)
      << "raw " << raw_low << " mapped " << mapped_low;
}

TEST(PerformerMapping, AClipOnTheCharacterSkeletonIsLeftAsItIs) {
  FG_REQUIRE_MOCAP();
  const Motion clip = import_or_fail("sneak/hdm05/HDM_bd_sneak2StepsLStart_001_120.amc");
  auto mapped = map_onto_character(clip, character_skeleton(clip));
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  EXPECT_TRUE(mapped->report.identical);
  EXPECT_EQ(mapped->report.root_scale, 1.0);
  EXPECT_EQ(mapped->motion.translations.size(), clip.translations.size());
  for (std::size_t i = 0; i < clip.translations.size(); ++i)
    ASSERT_EQ(mapped->motion.translations[i].y, clip.translations[i].y);
}

// The same body with a static root above its hips matches the body without
// it, both ways round.
TEST(PerformerMapping, StaticRootFileMatchesTheSameBodyWithoutIt) {
  FG_REQUIRE_MOCAP();
  const std::string file = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  ImportOptions io;
  io.fps = 30.0;
  auto original = import_motion(file, io);
  ASSERT_TRUE(original) << original.error().to_string();
  // At the origin, unturned: the body's world positions are the original's.
  auto wrapped = test::import_with_static_root(file, "0 0 0 0 0 0", io);
  ASSERT_TRUE(wrapped) << wrapped.error().to_string();
  ASSERT_EQ(wrapped->motion.joint_count(), original->motion.joint_count() + 1);

  // Wrapped clip onto the plain character.
  auto a = map_onto_character(wrapped->motion, character_skeleton(original->motion));
  ASSERT_TRUE(a) << a.error().to_string();
  EXPECT_EQ(a->report.root_scale, 1.0) << a->report.root_scale - 1.0;
  EXPECT_TRUE(a->report.missing.empty());
  EXPECT_TRUE(a->report.dropped.empty());
  // Plain clip onto the wrapped file's character (its body, without the root).
  const Skeleton wrapped_character = character_skeleton(wrapped->motion);
  EXPECT_EQ(wrapped_character.names, original->motion.skeleton.names);
  auto b = map_onto_character(original->motion, wrapped_character);
  ASSERT_TRUE(b) << b.error().to_string();
  EXPECT_EQ(b->report.root_scale, 1.0);

  // Both give the original body's world positions.
  double worst = 0.0;
  for (int f = 0; f < original->motion.frame_count; f += 7) {
    const std::vector<Vec3> p = positions(original->motion, f);
    const std::vector<Vec3> q = positions(a->motion, f);
    const std::vector<Vec3> r = positions(b->motion, f);
    for (std::size_t j = 0; j < p.size(); ++j)
      worst = std::max({worst, distance(p[j], q[j]), distance(p[j], r[j])});
  }
  EXPECT_LT(worst, 1e-4);
}

// A clip of another topology is refused with one line naming the clip and
// the first main-chain joint it lacks.
TEST(PerformerMapping, AnotherTopologyIsRefusedNamingClipAndJoint) {
  FG_REQUIRE_MOCAP();
  const Motion cmu = import_or_fail("walk/cmu_cgspeed/144_03.bvh");
  const Motion snu = import_or_fail("walk/cmu69_snu_retarget/69_06_1.bvh");
  const Motion tennis = import_or_fail("batting/snu_tennis/tennis_KangTennisF15.bvh");

  auto r = map_onto_character(snu, character_skeleton(cmu));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().file, snu.source);
  EXPECT_NE(r.error().message.find("'LHipJoint'"), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().to_string().find('\n'), std::string::npos);

  // SNU's two skeletons: the tennis one has no Spine2 (and spells HEad).
  r = map_onto_character(tennis, character_skeleton(snu));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().file, tennis.source);
  EXPECT_NE(r.error().message.find("'Spine2'"), std::string::npos) << r.error().message;

  // Same names, another tree: a hand hung from the upper arm.
  Motion moved = cmu;
  const int hand = *moved.skeleton.find("LeftHand");
  moved.skeleton.parents[static_cast<std::size_t>(hand)] = *moved.skeleton.find("LeftArm");
  r = map_onto_character(moved, character_skeleton(cmu));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'LeftHand' hangs from 'LeftArm'"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("'LeftForeArm'"), std::string::npos) << r.error().message;

  // A joint off the main chain may be missing: it takes the rest rotation.
  Motion no_thumb = cmu;
  no_thumb.skeleton.names[static_cast<std::size_t>(*no_thumb.skeleton.find("LThumb"))] = "Thumb2";
  auto ok = map_onto_character(no_thumb, character_skeleton(cmu));
  ASSERT_TRUE(ok) << ok.error().to_string();
  EXPECT_EQ(ok->report.missing, std::vector<std::string>{"LThumb"});
  EXPECT_EQ(ok->report.dropped, std::vector<std::string>{"Thumb2"});
  const int thumb = *cmu.skeleton.find("LThumb");
  const Quat q = ok->motion.frame_rotations(5)[static_cast<std::size_t>(thumb)];
  EXPECT_EQ(q.w, 1.0f);
  EXPECT_EQ(q.x, 0.0f);
}

std::string write_temp(const std::string& text) {
  std::random_device random;
  const auto path = std::filesystem::temp_directory_path() /
                    ("fatgraph_joint_map_" + std::to_string(random()) + ".txt");
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

TEST(JointMap, ParsesPairsAndCommentsAndNamesTheLineOfErrors) {
  auto ok =
      parse_joint_map("# CMU to HDM05\n\nHips root   # the body\n\tLeftUpLeg\tlfemur\r\n", "m.txt");
  ASSERT_TRUE(ok) << ok.error().to_string();
  ASSERT_EQ(ok->entries.size(), 2u);
  EXPECT_EQ(ok->rename("Hips"), "root");
  EXPECT_EQ(ok->rename("LeftUpLeg"), "lfemur");
  EXPECT_EQ(ok->rename("Spine"), "Spine");
  EXPECT_EQ(ok->entries[1].line, 4);

  struct Bad {
    const char* text;
    int line;
    const char* says;
  };
  for (const Bad& bad :
       {Bad{"a b\nc d e\n", 2, "two joint names"}, Bad{"# x\n\nlonely\n", 3, "found 1"},
        Bad{"a b\nc d\na e\n", 3, "already mapped on line 1"},
        Bad{"a b\nc b\n", 2, "already the name of 'a' on line 1"}}) {
    auto r = parse_joint_map(bad.text, "m.txt");
    ASSERT_FALSE(r) << bad.text;
    EXPECT_EQ(r.error().file, "m.txt");
    EXPECT_EQ(r.error().line, bad.line) << bad.text;
    EXPECT_NE(r.error().message.find(bad.says), std::string::npos) << r.error().message;
  }

  const std::string path = write_temp("Hips root\nLeftUpLeg lfemur extra\n");
  auto r = read_joint_map(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string().rfind(path + ":2: ", 0), 0u) << r.error().to_string();
}

// A CMU clip onto an HDM05 actor's skeleton through a map of the names:
// the same body plan under other names.
TEST(JointMap, MapsACmuClipOntoAnHdm05Skeleton) {
  FG_REQUIRE_MOCAP();
  const Motion cmu = import_or_fail("walk/cmu_cgspeed/144_03.bvh");
  const Motion hdm = import_or_fail("sneak/hdm05/HDM_bd_sneak2StepsLStart_001_120.amc");
  const Skeleton character = character_skeleton(hdm);

  auto unmapped = map_onto_character(cmu, character);
  ASSERT_FALSE(unmapped);
  EXPECT_NE(unmapped.error().message.find("'root'"), std::string::npos) << unmapped.error().message;

  const std::string path = write_temp(
      "# CMU cgspeed names -> HDM05 ASF bones\n"
      "Hips root\n"
      "LHipJoint lhipjoint\nLeftUpLeg lfemur\nLeftLeg ltibia\nLeftFoot lfoot\nLeftToeBase ltoes\n"
      "RHipJoint rhipjoint\nRightUpLeg rfemur\nRightLeg rtibia\nRightFoot rfoot\n"
      "RightToeBase rtoes\n"
      "LowerBack lowerback\nSpine upperback\nSpine1 thorax\nNeck lowerneck\nNeck1 upperneck\n"
      "Head head\n"
      "LeftShoulder lclavicle\nLeftArm lhumerus\nLeftForeArm lradius   # elbow\n");
  auto map = read_joint_map(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(map) << map.error().to_string();
  ASSERT_TRUE(check_joint_map_targets(*map, character));
  auto mapped = map_onto_character(cmu, character, *map);
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  const MappingReport& rep = mapped->report;
  // Unmapped on either side: the right arm and the hands.
  EXPECT_NE(std::find(rep.missing.begin(), rep.missing.end(), "rhumerus"), rep.missing.end());
  EXPECT_NE(std::find(rep.dropped.begin(), rep.dropped.end(), "RightArm"), rep.dropped.end());
  EXPECT_EQ(rep.missing.size() + 20, static_cast<std::size_t>(character.joint_count()));
  EXPECT_EQ(rep.dropped.size() + 20, static_cast<std::size_t>(cmu.joint_count()));
  EXPECT_NEAR(rep.root_scale, leg_length(character) / leg_length(cmu.skeleton), 1e-9);
  // The knee's rotation is the CMU knee's.
  const int knee = *character.find("ltibia"), cmu_knee = *cmu.skeleton.find("LeftLeg");
  const Quat a = mapped->motion.frame_rotations(40)[static_cast<std::size_t>(knee)];
  const Quat b = cmu.frame_rotations(40)[static_cast<std::size_t>(cmu_knee)];
  EXPECT_EQ(a.w, b.w);
  EXPECT_EQ(a.y, b.y);

  // A name the character lacks is refused with the map's line.
  auto typo = parse_joint_map("Hips root\nLeftUpLeg lfemr\n", "typo.txt");
  ASSERT_TRUE(typo);
  Status s = check_joint_map_targets(*typo, character);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().to_string().rfind("typo.txt:2: 'lfemr'", 0), 0u) << s.error().to_string();
}

}  // namespace
}  // namespace fg
