// Legs and foot contacts found in the data (offline/foot_contacts.h), and
// what the run time's foot locking does with them on a real walk: planted
// feet stop sliding, and the knee never steps more than the takes' own.
#include "fatgraph/offline/foot_contacts.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compiled_folder.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/synthesize.h"
#include "runtime_fixtures.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

std::string name(const Skeleton& s, int j) { return s.names[static_cast<std::size_t>(j)]; }

using test::build_folder;

// 60 s of random weights at hubs, with foot locking and without.
struct LockedAndFree {
  Synthesis on, off;
};
Result<LockedAndFree> synthesize_both(const rt::Asset& asset, std::uint64_t seed) {
  SynthesisOptions o;
  o.seconds = 60.0;
  o.seed = seed;
  auto on = synthesize(asset, {}, o);
  if (!on) return on.error();
  o.character.foot_locking = false;
  auto off = synthesize(asset, {}, o);
  if (!off) return off.error();
  return LockedAndFree{std::move(*on), std::move(*off)};
}

// CMU 144_03 at 30 fps and the asset compiled from it alone.
struct Walk144 {
  Motion take;
  test::CompiledCorpus corpus;
};
std::optional<Walk144> compile_walk_144_03() {
  const std::string file = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  auto m = import_motion(file, test::import_at_fps(30.0));
  if (!m) {
    ADD_FAILURE() << m.error().to_string();
    return std::nullopt;
  }
  test::CompiledCorpus c = test::compile_clips({m->motion}, {file});
  return Walk144{std::move(m->motion), std::move(c)};
}

TEST(FootContacts, TheSyntheticWalkHasTwoLegsThatTakeTurns) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  const rt::Asset& a = c.asset;
  ASSERT_EQ(a.legs().size(), 2u);
  const Skeleton& s = a.skeleton();
  for (const rt::Leg& l : a.legs()) {
    const std::string side = name(s, l.contact).substr(0, name(s, l.contact).size() - 7);
    EXPECT_EQ(name(s, l.contact), side + "ToeBase");
    EXPECT_EQ(name(s, l.ankle), side + "Foot");
    EXPECT_EQ(name(s, l.knee), side + "Leg");
    EXPECT_EQ(name(s, l.hip), side + "UpLeg");
  }
  ASSERT_EQ(a.contacts().size(), static_cast<std::size_t>(a.frame_count()) * 2u);
  // A walk: each foot planted for roughly half the time, and at every
  // moment at least one foot on the floor nearly always.
  long planted[2] = {0, 0}, neither = 0;
  for (int f = 0; f < a.frame_count(); ++f) {
    const std::uint8_t l = a.contacts()[static_cast<std::size_t>(f) * 2];
    const std::uint8_t r = a.contacts()[static_cast<std::size_t>(f) * 2 + 1];
    planted[0] += l;
    planted[1] += r;
    neither += (l == 0 && r == 0) ? 1 : 0;
  }
  for (long p : planted) {
    EXPECT_GT(p, 0.3 * a.frame_count());
    EXPECT_LT(p, 0.85 * a.frame_count());
  }
  EXPECT_LT(neither, 0.15 * a.frame_count());
}

TEST(FootContacts, NoLegsWithoutLongBonesAndShortPlantsAreDropped) {
  // A root with one short chain below it: a foot, but no knee or hip.
  Skeleton s;
  s.add_joint("Hips", -1, {0.0f, 1.0f, 0.0f});
  s.add_joint("LeftFoot", 0, {0.1f, -0.05f, 0.0f});
  s.add_joint("Head", 0, {0.0f, 0.6f, 0.0f});
  const std::vector<double> mean_y{1.0, 0.95, 1.6};
  EXPECT_TRUE(find_legs(s, mean_y, 1.7).empty());

  // A still foot on the floor for 2 frames between lifts: too short a plant.
  Skeleton leg;
  leg.add_joint("Hips", -1, {0.0f, 0.9f, 0.0f});
  leg.add_joint("UpLeg", 0, {0.1f, 0.0f, 0.0f});
  leg.add_joint("Leg", 1, {0.0f, -0.45f, 0.0f});
  leg.add_joint("Foot", 2, {0.0f, -0.42f, 0.0f});
  Motion m;
  m.skeleton = leg;
  m.frame_count = 20;
  const std::vector<rt::Leg> legs = find_legs(leg, std::vector<double>{0.9, 0.9, 0.45, 0.03}, 1.7);
  ASSERT_EQ(legs.size(), 1u);
  EXPECT_EQ(legs[0].hip, 1);
  EXPECT_EQ(legs[0].knee, 2);
  EXPECT_EQ(legs[0].ankle, 3);
  EXPECT_EQ(legs[0].contact, 3);
  std::vector<Vec3> pos(static_cast<std::size_t>(m.frame_count) * 4);
  for (int f = 0; f < m.frame_count; ++f) {
    // Raised 0.3 m except frames 8 and 9 (down, still) and the last 8 (down, still).
    const bool down = f == 8 || f == 9 || f >= 12;
    pos[static_cast<std::size_t>(f) * 4 + 3] = {0.0f, down ? 0.0f : 0.3f, 0.0f};
  }
  const std::vector<std::uint8_t> c = label_contacts(m, pos, legs[0], 1.7);
  ASSERT_EQ(c.size(), 20u);
  EXPECT_EQ(c[8] + c[9], 0) << "a 2-frame plant is shorter than 0.1 s";
  int long_plant = 0;
  for (int f = 13; f < 20; ++f) long_plant += c[static_cast<std::size_t>(f)];
  EXPECT_EQ(long_plant, 7);
}

// The foot-locking figures on the real walk: 60 s of blends with
// locking on skate far less than with it off and than the take itself, and
// the knee's largest step stays within the take's p99.9 (no IK pops).
TEST(FootContacts, RealWalkWithLockingPlantsFeetWithoutKneePops) {
  FG_REQUIRE_MOCAP();
  const std::optional<Walk144> w = compile_walk_144_03();
  ASSERT_TRUE(w);
  const test::CompiledCorpus& c = w->corpus;
  const Motion& take_motion = w->take;
  ASSERT_EQ(c.asset.legs().size(), 2u);
  EXPECT_EQ(name(c.asset.skeleton(), c.asset.legs()[0].knee).find("Leg") != std::string::npos,
            true);
  SynthesisOptions o;
  o.seconds = 60.0;
  o.seed = 5;
  auto on = synthesize(c.asset, {}, o);
  o.character.foot_locking = false;
  auto off = synthesize(c.asset, {}, o);
  ASSERT_TRUE(on && off);
  const MotionQuality take = measure_quality(take_motion);
  const MotionQuality q_on = measure_quality(on->motion);
  const MotionQuality q_off = measure_quality(off->motion);
  const std::vector<double> take_knee = knee_angle_steps(take_motion);
  const std::vector<double> knee_on = knee_angle_steps(on->motion);
  ASSERT_FALSE(take_knee.empty());
  ASSERT_FALSE(knee_on.empty());
  const double take_p999 = quantile(take_knee, 0.999);
  const double on_max = quantile(knee_on, 1.0);
  std::printf(
      "foot skating: take %.4f, locking on %.4f (%.2fx), off %.4f (%.2fx) heights/s; knee step "
      "max %.3f vs the take's p99.9 %.3f rad; largest rotation step %.3f vs %.3f\n",
      take.foot_skating, q_on.foot_skating, q_on.foot_skating / take.foot_skating,
      q_off.foot_skating, q_off.foot_skating / take.foot_skating, on_max, take_p999,
      q_on.max_rotation_step, take.max_rotation_step);
  EXPECT_LE(q_on.foot_skating, 1.0 * take.foot_skating);
  EXPECT_LE(q_on.foot_skating, 0.6 * q_off.foot_skating);
  EXPECT_LE(on_max, take_p999);
  EXPECT_LE(q_on.max_rotation_step, take.max_rotation_step);
}

// At a hub the inertialization offset keeps the old blend's pose and decays
// to the new one's, which moves a planted foot relative to the root by the
// two poses' difference: with the root following the blend alone, that foot
// slid over the offset's life, and 144_03 skated 1.44 times its take without
// locking. Anchored, the root makes that move instead (and targets and
// predictions count it), so the foot stays where it stood.
TEST(FootContacts, AnchoredHubsKeepPlantedFeetStillWithoutLocking) {
  FG_REQUIRE_MOCAP();
  const std::optional<Walk144> w = compile_walk_144_03();
  ASSERT_TRUE(w);
  const test::CompiledCorpus& c = w->corpus;
  const Motion& take_motion = w->take;
  ASSERT_EQ(c.asset.legs().size(), 2u);
  SynthesisOptions o;
  o.seconds = 60.0;
  o.seed = 5;
  o.character.foot_locking = false;
  auto anchored = synthesize(c.asset, {}, o);
  o.character.anchor_feet_at_hubs = false;
  auto loose = synthesize(c.asset, {}, o);
  ASSERT_TRUE(anchored && loose);
  const double take = measure_quality(take_motion).foot_skating;
  const MotionQuality q_anchored = measure_quality(anchored->motion);
  const MotionQuality q_loose = measure_quality(loose->motion);
  std::printf(
      "144_03 without locking: skating %.4f anchored (%.2fx the take's), %.4f not (%.2fx); "
      "largest rotation step %.3f and %.3f rad; root speed %.3f and %.3f m/s\n",
      q_anchored.foot_skating, q_anchored.foot_skating / take, q_loose.foot_skating,
      q_loose.foot_skating / take, q_anchored.max_rotation_step, q_loose.max_rotation_step,
      q_anchored.root_speed_mean, q_loose.root_speed_mean);
  EXPECT_LE(q_anchored.foot_skating, 1.2 * take);
  EXPECT_LE(q_anchored.foot_skating, 0.85 * q_loose.foot_skating);
  // The root makes the hub's small moves, it does not glide: its mean speed
  // stays within 5% of the blend's own.
  EXPECT_LE(q_anchored.root_speed_mean, 1.05 * q_loose.root_speed_mean);
  // The pose is the same; only the root's floor path moves.
  EXPECT_NEAR(q_anchored.max_rotation_step, q_loose.max_rotation_step, 1e-3);
}

// HDM05's sneaking, built as `bench quality` builds it (pose threshold
// 0.11): its hubs join poses far apart, so for a few frames after a hub the
// inertialized pose carries forward, at up to 3 m/s, a foot that the new
// members label planted. Held there, the knee bent 0.43 rad in one frame
// (1.8 times its largest step without locking, 2.6 times the takes'
// p99.9) and the feet skated more with locking than without (2.1 and 1.7
// times the takes). A foot the blend moves along the floor faster than a
// touch-down glide can absorb is now not held (Character::lock_feet).
TEST(FootContacts, FeetCarriedAcrossAHubAreNotHeldAgainstTheBlend) {
  FG_REQUIRE_MOCAP();
  auto c = test::build_sneaking();
  ASSERT_TRUE(c) << c.error().to_string();
  ASSERT_GE(c->built.clips.size(), 10u);
  ASSERT_EQ(c->asset.legs().size(), 2u);
  auto runs = synthesize_both(c->asset, 1);
  ASSERT_TRUE(runs) << runs.error().to_string();
  const Motion &on = runs->on.motion, &off = runs->off.motion;
  const std::vector<double> knee_on = knee_angle_steps(on), knee_off = knee_angle_steps(off);
  const double on_max = quantile(knee_on, 1.0), off_max = quantile(knee_off, 1.0);
  const double skate_on = measure_quality(on).foot_skating,
               skate_off = measure_quality(off).foot_skating;
  std::printf(
      "sneaking: knee step max %.3f with locking, %.3f without; skating %.4f with, %.4f "
      "without (heights/s)\n",
      on_max, off_max, skate_on, skate_off);
  EXPECT_LE(on_max, 1.25 * off_max);
  EXPECT_LE(skate_on, 0.8 * skate_off);
}

// CMU's batter (124_07) stands on both feet nearly all the time: the labels
// say planted in 83-90% of the frames and rarely fall. Where a hub moves a
// standing foot more than foot_unlock_distance, the lock tears; a torn foot
// used to wait for its label to fall and rise again, which a standing foot's
// never does, and slid with the blend for the rest of the run (skating 1.65
// times the take's with locking, as much as without it). It now plants again
// once its release has brought it back near the blend.
TEST(FootContacts, AStandingFootTornFromItsLockIsLockedAgain) {
  FG_REQUIRE_MOCAP();
  auto c = build_folder("batting/cmu_cgspeed");
  ASSERT_TRUE(c) << c.error().to_string();
  ASSERT_EQ(c->built.clips.size(), 1u);
  ASSERT_EQ(c->asset.legs().size(), 2u);
  auto runs = synthesize_both(c->asset, 1);
  ASSERT_TRUE(runs) << runs.error().to_string();
  const Motion &on = runs->on.motion, &off = runs->off.motion;
  const std::vector<Motion>& takes = c->built.clips;
  const double take = measure_quality(takes[0]).foot_skating;
  const double skate_on = measure_quality(on).foot_skating,
               skate_off = measure_quality(off).foot_skating;
  const double knee_on = quantile(knee_angle_steps(on), 1.0),
               knee_take = quantile(knee_angle_steps(takes[0]), 0.999);
  std::printf(
      "batter: skating %.4f with locking (%.2fx the take's), %.4f without (%.2fx); knee step "
      "max %.3f vs the take's p99.9 %.3f rad\n",
      skate_on, skate_on / take, skate_off, skate_off / take, knee_on, knee_take);
  EXPECT_LE(skate_on, 0.75 * take);
  EXPECT_LE(skate_on, 0.5 * skate_off);
  EXPECT_LE(knee_on, knee_take);
}

// Where a lock lets go while the blend already bends the knee fast (a
// walk's toe-off, a kick's chamber), the release's spring used to add its
// own turn to the blend's: with locking, CMU 16's largest knee step was
// 0.368 rad against its takes' p99.9 of 0.290 (0.273 without locking), the
// CMU kicks' 0.530 against 0.475 (0.466 without). The IK now turns a knee
// away from the blend's angle, and back, at most foot_knee_rate.
TEST(FootContacts, ALetGoFootDoesNotAddItsSpringToTheKnee) {
  FG_REQUIRE_MOCAP();
  for (const auto& [folder, profile] :
       {std::pair{"walk/cmu16_snu_retarget", BuildProfile::kGeneral},
        std::pair{"kicks/cmu_cgspeed", BuildProfile::kKicks}}) {
    BuildRequest request;
    request.profile = profile;
    auto c = build_folder(folder, request);
    ASSERT_TRUE(c) << c.error().to_string();
    ASSERT_GE(c->built.clips.size(), 2u) << folder;
    ASSERT_EQ(c->asset.legs().size(), 2u) << folder;
    std::vector<double> takes;
    for (const Motion& clip : c->built.clips) {
      const std::vector<double> k = knee_angle_steps(clip);
      takes.insert(takes.end(), k.begin(), k.end());
    }
    const double take_p999 = quantile(takes, 0.999);
    double worst = 0.0, worst_free = 0.0;
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      auto runs = synthesize_both(c->asset, seed);
      ASSERT_TRUE(runs) << runs.error().to_string();
      const Motion &on = runs->on.motion, &off = runs->off.motion;
      worst = std::max(worst, quantile(knee_angle_steps(on), 1.0));
      worst_free = std::max(worst_free, quantile(knee_angle_steps(off), 1.0));
    }
    std::printf("%s: knee step max %.3f with locking, %.3f without, takes' p99.9 %.3f rad\n",
                folder, worst, worst_free, take_p999);
    EXPECT_LE(worst, take_p999) << folder;
  }
}

// Locking changes the legs, not the blend: frame by frame, the knee with
// locking may step no more than the same run's knee without it, or
// foot_knee_rate, whichever is more. On the sneaking the IK used to add
// its rate to a blend that already bent the knee fast: 0.190 rad in a
// frame where the blend's stepped 0.168 (the takes' largest: 0.180).
TEST(FootContacts, TheIkNeverTurnsAKneeFasterThanItsBlend) {
  FG_REQUIRE_MOCAP();
  auto c = test::build_sneaking();
  ASSERT_TRUE(c) << c.error().to_string();
  const double rate = rt::CharacterOptions{}.foot_knee_rate / c->asset.fps();
  double worst_excess = -1.0, largest_on = 0.0, largest_off = 0.0;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    auto runs = synthesize_both(c->asset, seed);
    ASSERT_TRUE(runs) << runs.error().to_string();
    const std::vector<double> on = knee_angle_steps(runs->on.motion),
                              off = knee_angle_steps(runs->off.motion);
    ASSERT_EQ(on.size(), off.size());
    for (std::size_t f = 2; f < on.size(); ++f) {
      worst_excess = std::max(worst_excess, on[f] - std::max(off[f], rate));
      largest_on = std::max(largest_on, on[f]);
      largest_off = std::max(largest_off, off[f]);
    }
  }
  std::printf(
      "sneaking: knee step max %.4f with locking, %.4f without; worst frame over the bound "
      "%+.4f rad\n",
      largest_on, largest_off, worst_excess);
  EXPECT_LE(worst_excess, 2e-3);  // the BVH's printed digits
  EXPECT_LE(largest_on, largest_off + 2e-3);
}

}  // namespace
}  // namespace fg
