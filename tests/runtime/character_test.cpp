// The character: a member at weight 1 plays back exactly, blends follow the
// paper's timing, hubs are crossed without a pop, nothing is allocated per
// frame, and the crowd computes what the characters compute alone.
#include "fatgraph/runtime/character.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "allocation_counter.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/runtime/blend.h"
#include "fatgraph/runtime/crowd.h"
#include "runtime_fixtures.h"

namespace fg::rt {
namespace {

const test::CompiledCorpus& walk() {
  static const test::CompiledCorpus c = test::synthetic_walk_asset();
  return c;
}

TEST(Character, SyntheticWalkCompilesToOneHubOneFatEdge) {
  const Asset& a = walk().asset;
  ASSERT_EQ(a.hubs().size(), 1u);
  ASSERT_EQ(a.fat_edges().size(), 1u);
  EXPECT_GE(a.fat_edges()[0].member_count, 30);
  EXPECT_EQ(walk().report.fat_edges_dropped, 0);
}

// One member at weight 1 reproduces that member's frames: local rotations
// to 1e-6 and the root path (in the segment's start frame) to 1e-4 m.
TEST(Character, OneMemberAtWeightOneReproducesItsFrames) {
  const test::CompiledCorpus& c = walk();
  const Asset& a = c.asset;
  const int fat_edge = 0;
  for (int member : {0, 5, a.fat_edges()[0].member_count - 1}) {
    const Member& m = a.edge_members(fat_edge)[static_cast<std::size_t>(member)];
    const Segment& seg = a.segments()[static_cast<std::size_t>(m.segment)];
    const Motion& clip = c.clips[static_cast<std::size_t>(seg.clip)];
    // The blend itself: foot locking would move the legs of a member whose
    // feet slide in the source (its labels say planted where it moves).
    auto ch = Character::create(a, {.foot_locking = false});
    ASSERT_TRUE(ch);
    std::vector<float> w(static_cast<std::size_t>(a.fat_edges()[0].member_count), 0.0f);
    w[static_cast<std::size_t>(member)] = 1.0f;
    ASSERT_TRUE(ch->set_weights(fat_edge, w));
    ch->update(0.0f);
    const Quat q0 = clip.frame_rotations(seg.source_first)[0];
    const Vec3 p0 = clip.root_translation(seg.source_first);
    // The compiler's heading of the first frame, recovered from the tilt.
    const Quat tilt0 = a.rotation(seg.first_frame, 0);
    const Quat start_yaw = q0 * conjugate(tilt0);  // R_y(heading of frame 0)
    double worst_rot = 0.0, worst_root = 0.0, worst_root_rot = 0.0;
    for (int f = 0; f + 1 < seg.frame_count; ++f) {
      if (f > 0) ch->update(static_cast<float>(1.0 / a.fps()));
      ASSERT_EQ(ch->edges_started(), 1u) << "left the segment early at frame " << f;
      const auto src = clip.frame_rotations(seg.source_first + f);
      const auto got = ch->local_rotations();
      for (int j = 1; j < a.joint_count(); ++j) {
        const Quat s = src[static_cast<std::size_t>(j)], g = got[static_cast<std::size_t>(j)];
        const float sign = dot(s, g) < 0.0f ? -1.0f : 1.0f;
        worst_rot = std::max(
            {worst_rot, double(std::fabs(s.w - sign * g.w)), double(std::fabs(s.x - sign * g.x)),
             double(std::fabs(s.y - sign * g.y)), double(std::fabs(s.z - sign * g.z))});
      }
      // Root: the source's, moved so that its first frame sits at the origin
      // facing +Z (the character's start).
      const Vec3 p = clip.root_translation(seg.source_first + f);
      const Vec3 expected_h = rotate(conjugate(start_yaw), Vec3{p.x - p0.x, 0.0f, p.z - p0.z});
      const Vec3 got_p = ch->root().translation;
      worst_root =
          std::max({worst_root, double(std::fabs(got_p.x - expected_h.x)),
                    double(std::fabs(got_p.z - expected_h.z)), double(std::fabs(got_p.y - p.y))});
      const Quat expected_root =
          conjugate(start_yaw) * clip.frame_rotations(seg.source_first + f)[0];
      worst_root_rot =
          std::max(worst_root_rot, double(angle_between(expected_root, ch->root().rotation)));
    }
    EXPECT_LT(worst_rot, 1e-6) << "member " << member;
    EXPECT_LT(worst_root, 1e-4) << "member " << member;
    EXPECT_LT(worst_root_rot, 1e-3) << "member " << member;  // float angle_between resolves ~5e-4
  }
}

// Eq. (2): with weight 1 on one member the reference time advances at the
// rate that plays that member in its own duration.
TEST(Character, TimeWarpPlaysEachMemberInItsOwnDuration) {
  const Asset& a = walk().asset;
  const auto members = a.edge_members(0);
  for (std::size_t i = 0; i < members.size(); i += 7) {
    auto ch = Character::create(a, {.inertialization_halflife = 0.0f});
    ASSERT_TRUE(ch);
    std::vector<float> w(members.size(), 0.0f);
    w[i] = 1.0f;
    ASSERT_TRUE(ch->set_weights(0, w));
    const int frames = a.segments()[static_cast<std::size_t>(members[i].segment)].frame_count;
    const double dt = 1.0 / a.fps() / 4.0;
    int steps = 0;
    while (ch->edges_started() == 1 && steps < 100000) {
      ch->update(static_cast<float>(dt));
      ++steps;
    }
    // The edge ends when the member's last frame is reached.
    EXPECT_NEAR(ch->edge_start_time(), (frames - 1) / a.fps(), 1e-3) << "member " << i;
  }
}

// The dominant eigenvector of Σ wᵢ qᵢqᵢᵀ by a full 4x4 eigen-solve, for
// checking the power iteration.
Quat eigen_average(const std::vector<Quat>& q, const std::vector<float>& w) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Eigen::Vector4d v(q[i].w, q[i].x, q[i].y, q[i].z);
    m += double(w[i]) * v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> s(m);
  const Eigen::Vector4d v = s.eigenvectors().col(3);
  return {float(v[0]), float(v[1]), float(v[2]), float(v[3])};
}

TEST(Blend, PowerIterationMatchesTheFullEigenSolve) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  // Worst angle to the exact answer: [start distance][steps 1..3], and nlerp.
  const float distances[2] = {0.02f, 0.1f};
  double worst[2][3] = {}, worst_nlerp = 0.0;
  for (int trial = 0; trial < 4000; ++trial) {
    // A joint's samples: a random centre, members spread up to ~0.25 rad
    // (similar motions), random signs (q and -q are the same rotation).
    const Quat centre = normalize(Quat{n(rng), n(rng), n(rng), n(rng)});
    const float spread = 0.15f * u(rng);
    std::vector<Quat> q;
    std::vector<float> w;
    const int k = 2 + trial % 7;
    for (int i = 0; i < k; ++i) {
      Quat s = quat_from_rotation_vector(Vec3{n(rng), n(rng), n(rng)} * spread) * centre;
      if (u(rng) < 0.5f) s = -s;
      q.push_back(s);
      w.push_back(0.05f + u(rng));
    }
    const Quat exact = eigen_average(q, w);
    for (int d = 0; d < 2; ++d) {
      // The start: the previous frame's answer, some way from this one's.
      const Quat start =
          quat_from_rotation_vector(normalize(Vec3{n(rng), n(rng), n(rng)}) * distances[d]) * exact;
      for (int steps = 1; steps <= 3; ++steps) {
        const Quat got = blend_rotations_power(q, w, start, steps);
        worst[d][steps - 1] = std::max(worst[d][steps - 1], double(angle_between(got, exact)));
        EXPECT_GT(dot(got, start), 0.0f);  // stays in the start's hemisphere
      }
    }
    worst_nlerp = std::max(worst_nlerp, double(angle_between(blend_rotations_nlerp(q, w), exact)));
  }
  std::printf(
      "worst angle to the eigen-solve (rad): start 0.02 away: 1 step %.1e, 2 %.1e, 3 %.1e; "
      "start 0.1 away: 1 step %.1e, 2 %.1e, 3 %.1e; nlerp %.1e\n",
      worst[0][0], worst[0][1], worst[0][2], worst[1][0], worst[1][1], worst[1][2], worst_nlerp);
  EXPECT_LT(worst[0][0], 1e-3);  // the run time's default: one step a frame
  EXPECT_LT(worst[1][1], 1e-3);
  EXPECT_LT(worst[1][2], 2e-4);
}

TEST(Character, NothingIsAllocatedPerFrame) {
  const Asset& a = walk().asset;
  auto ch = Character::create(a);
  ASSERT_TRUE(ch);
  const int members = a.fat_edges()[0].member_count;
  std::vector<float> w(static_cast<std::size_t>(members), 0.0f);
  std::vector<Quat> pose(static_cast<std::size_t>(a.joint_count()));
  std::vector<Transform> world(static_cast<std::size_t>(a.joint_count()));
  Vec3 root{}, moved{};
  std::uint64_t started = 0, events = 0;
  test::start_counting_allocations();
  for (int f = 0; f < 10000; ++f) {
    // Weights change every frame, sometimes all members; queue actions too.
    std::fill(w.begin(), w.end(), 0.0f);
    const int k = f % 97 == 0 ? members : 1 + f % 8;
    for (int i = 0; i < k; ++i)
      w[static_cast<std::size_t>((f + 3 * i) % members)] = 1.0f + float(i);
    if (!ch->set_weights(0, w)) break;
    if (f % 50 == 0 && !ch->set_weights_at_next_start(0, w)) break;
    if (f % 333 == 0 && !ch->queue_action(0)) break;
    if (f % 1000 == 500 && !ch->set_root({float(f % 7), 0.0f, 1.0f}, 0.001f * float(f))) break;
    ch->update(1.0f / 30.0f);
    moved = moved + ch->root_motion().translation;
    for (const Event& e : ch->events()) events += e.type == EventType::kEdgeStarted ? 1 : 0;
    ch->pose(pose, root);
    ch->forward_kinematics();
    ch->forward_kinematics(world);
    started = ch->edges_started();
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0);
  EXPECT_GT(started, 100u);  // many hub transitions happened
  EXPECT_TRUE(is_finite(root));
  EXPECT_TRUE(is_finite(moved));
  EXPECT_EQ(events, started);  // every edge start was reported, create()'s too
  // Foot locking ran in that loop: the walk has two legs and plants them.
  ASSERT_EQ(a.legs().size(), 2u);
  EXPECT_TRUE(ch->foot_planted(0) || ch->foot_planted(1) || ch->foot_contact(0) < 0.5f ||
              ch->foot_contact(1) < 0.5f);
}

// Foot locking: while a leg is planted its contact joint stays where it
// touched down (the IK holds it within millimetres) where the blend's own
// foot slides, releases return the foot without a jump, and the root is the
// same with locking on or off.
// Random mixes of fat edge 0 for two characters that play the same edges
// (one locking its feet, one not): a fresh mix at the first frame and
// whenever a new edge starts, member f % members always in it.
class SharedRandomMixes {
 public:
  SharedRandomMixes(int members, unsigned seed)
      : w_(static_cast<std::size_t>(members), 0.0f), rng_(seed) {}
  bool update(int f, Character& a, Character& b) {
    if (a.edges_started() == b.edges_started() && f != 0) return true;
    for (float& x : w_) x = u_(rng_) < 0.3f ? u_(rng_) : 0.0f;
    w_[static_cast<std::size_t>(f) % w_.size()] = 1.0f;
    return static_cast<bool>(a.set_weights_at_next_start(0, w_)) &&
           static_cast<bool>(b.set_weights_at_next_start(0, w_));
  }

 private:
  std::vector<float> w_;
  std::mt19937 rng_;
  std::uniform_real_distribution<float> u_{0.0f, 1.0f};
};

TEST(Character, PlantedFeetStayPutAndLetGoSmoothly) {
  const Asset& a = walk().asset;
  ASSERT_EQ(a.legs().size(), 2u);
  CharacterOptions on, off;
  off.foot_locking = false;
  auto locked = Character::create(a, on);
  auto free = Character::create(a, off);
  ASSERT_TRUE(locked && free);
  const int members = a.fat_edges()[0].member_count;
  SharedRandomMixes mixes(members, 7);
  int planted_frames = 0, plants = 0;
  float worst_hold = 0.0f, worst_jump = 0.0f;
  std::vector<int> planted_for(a.legs().size(), 0);
  std::vector<Vec3> last(a.legs().size()), last_free(a.legs().size());
  double free_slide = 0.0, locked_slide = 0.0;
  for (int f = 0; f < 1800; ++f) {
    ASSERT_TRUE(mixes.update(f, *locked, *free));
    locked->update(1.0f / 30.0f);
    free->update(1.0f / 30.0f);
    const std::span<const Transform> g = locked->forward_kinematics();
    const std::span<const Transform> gf = free->forward_kinematics();
    for (std::size_t l = 0; l < a.legs().size(); ++l) {
      const Vec3 p = g[static_cast<std::size_t>(a.legs()[l].contact)].translation;
      const Vec3 pf = gf[static_cast<std::size_t>(a.legs()[l].contact)].translation;
      if (locked->foot_planted(static_cast<int>(l))) {
        ++planted_frames;
        // Past the touch-down's glide (8 frames: 2.2 half-lives).
        if (planted_for[l] >= 8)
          worst_hold =
              std::max(worst_hold, length(p - locked->foot_lock_position(static_cast<int>(l))));
        if (planted_for[l] >= 8) {
          locked_slide += std::hypot(p.x - last[l].x, p.z - last[l].z);
          free_slide += std::hypot(pf.x - last_free[l].x, pf.z - last_free[l].z);
        }
        if (planted_for[l] == 0) ++plants;
      }
      if (f > 0) worst_jump = std::max(worst_jump, length(p - last[l]));
      planted_for[l] = locked->foot_planted(static_cast<int>(l)) ? planted_for[l] + 1 : 0;
      last[l] = p;
      last_free[l] = pf;
    }
  }
  std::printf(
      "planted %d frames, %d plants; held within %.4f m; slide locked %.4f m, free %.4f m\n",
      planted_frames, plants, worst_hold, locked_slide, free_slide);
  // Both characters play the same edges and weights: only the feet differ.
  EXPECT_EQ(locked->edges_started(), free->edges_started());
  EXPECT_NEAR(locked->root().translation.x, free->root().translation.x, 1e-3f);
  EXPECT_GT(plants, 40);
  EXPECT_GT(planted_frames, 600);
  // Once the touch-down's glide is over (8 frames), held within a few
  // millimetres (the IK's soft reach near a straight leg), sliding under a
  // tenth of what the blend's own feet slide in the same frames. (The lock
  // holds the foot along the floor at the blend's height, so a leg
  // straight in mid-stance still falls a little short, and so does a knee
  // the IK may not turn faster than the blend's: 1.9 mm at most and
  // 0.063 m in all here, 0.059 m without that bound, against 0.78 m for
  // the blend.)
  EXPECT_LT(worst_hold, 0.003f * a.height());
  EXPECT_LT(locked_slide, 0.1 * free_slide);
  // No jump of a foot larger than a swinging foot's step (5 m/s at 30 fps).
  EXPECT_LT(worst_jump, 5.0f / 30.0f);
}

// Switching foot locking off while walking lets the planted feet go without
// a jump and ends on the blend's own pose (the same as a character that never
// locked); switching it on again plants feet at their next touch-down.
TEST(Character, FootLockingSwitchesOffSmoothlyAndOnAgain) {
  const Asset& a = walk().asset;
  ASSERT_EQ(a.legs().size(), 2u);
  auto ch = Character::create(a);
  auto free = Character::create(a, {.foot_locking = false});
  ASSERT_TRUE(ch && free);
  auto contacts = [&](Character& c) {
    const std::span<const Transform> g = c.forward_kinematics();
    return std::array<Vec3, 2>{g[static_cast<std::size_t>(a.legs()[0].contact)].translation,
                               g[static_cast<std::size_t>(a.legs()[1].contact)].translation};
  };
  int planted = 0;
  for (int f = 0; f < 90; ++f) {
    ch->update(1.0f / 30.0f);
    free->update(1.0f / 30.0f);
    planted += ch->foot_planted(0) + ch->foot_planted(1);
  }
  EXPECT_GT(planted, 60);
  ch->set_foot_locking(false);
  EXPECT_FALSE(ch->foot_locking());
  std::array<Vec3, 2> last = contacts(*ch);
  float worst_jump = 0.0f;
  for (int f = 0; f < 60; ++f) {
    ch->update(1.0f / 30.0f);
    free->update(1.0f / 30.0f);
    const std::array<Vec3, 2> now = contacts(*ch);
    for (int l = 0; l < 2; ++l) worst_jump = std::max(worst_jump, length(now[l] - last[l]));
    last = now;
    EXPECT_FALSE(ch->foot_planted(0) || ch->foot_planted(1));
  }
  EXPECT_LT(worst_jump, 5.0f / 30.0f);  // no faster than a swinging foot
  // Two seconds later both play the blend's pose exactly.
  const std::array<Vec3, 2> mine = contacts(*ch), theirs = contacts(*free);
  EXPECT_LT(length(mine[0] - theirs[0]), 1e-5f);
  EXPECT_LT(length(mine[1] - theirs[1]), 1e-5f);
  ch->set_foot_locking(true);
  planted = 0;
  for (int f = 0; f < 60; ++f) {
    ch->update(1.0f / 30.0f);
    planted += ch->foot_planted(0) + ch->foot_planted(1);
  }
  EXPECT_GT(planted, 30);
}

// The knee's angle between thigh and shin, from world transforms.
float knee_angle(std::span<const Transform> g, const Leg& leg) {
  const Vec3 up = g[static_cast<std::size_t>(leg.hip)].translation -
                  g[static_cast<std::size_t>(leg.knee)].translation;
  const Vec3 down = g[static_cast<std::size_t>(leg.ankle)].translation -
                    g[static_cast<std::size_t>(leg.knee)].translation;
  return std::acos(std::clamp(dot(up, down) / (length(up) * length(down)), -1.0f, 1.0f));
}

// Foot locking turns a knee away from the blend's angle, and back, no faster
// than foot_knee_rate: the locked knee's angle minus the same blend's
// unlocked one changes by at most that rate times the frame time, whatever
// the locks and releases do, and a tighter rate binds more often.
TEST(Character, FootLockingTurnsTheKneeNoFasterThanItsRate) {
  const Asset& a = walk().asset;
  ASSERT_EQ(a.legs().size(), 2u);
  const int members = a.fat_edges()[0].member_count;
  for (const float rate : {0.75f, 3.0f}) {
    CharacterOptions on, off;
    on.foot_knee_rate = rate;
    off.foot_locking = false;
    auto locked = Character::create(a, on);
    auto free = Character::create(a, off);
    ASSERT_TRUE(locked && free);
    SharedRandomMixes mixes(members, 11);
    const float dt = 1.0f / 30.0f;
    float worst = 0.0f, largest = 0.0f;
    std::array<float, 2> last{};
    for (int f = 0; f < 900; ++f) {
      ASSERT_TRUE(mixes.update(f, *locked, *free));
      locked->update(dt);
      free->update(dt);
      const std::span<const Transform> g = locked->forward_kinematics();
      const std::span<const Transform> gf = free->forward_kinematics();
      for (std::size_t l = 0; l < 2; ++l) {
        const float turn = knee_angle(g, a.legs()[l]) - knee_angle(gf, a.legs()[l]);
        if (f > 0) worst = std::max(worst, std::fabs(turn - last[l]));
        largest = std::max(largest, std::fabs(turn));
        last[l] = turn;
      }
    }
    std::printf(
        "rate %.2f rad/s: the IK's turn of a knee changed by %.4f rad a frame at most "
        "(bound %.4f); largest turn %.3f rad\n",
        rate, worst, rate * dt, largest);
    EXPECT_LE(worst, rate * dt + 1e-3f);
    EXPECT_GT(largest, 2.0f * rate * dt);  // the IK does turn the knees
  }
}

// The reachable grid cell nearest the middle of the space's box.
PlanePoint reachable_point_nearest_the_middle(const Asset& a, const ParameterSpace& space) {
  PlanePoint p{};
  float best = INFINITY;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      const float u = -0.95f + 0.1f * static_cast<float>(i),
                  v = -0.95f + 0.1f * static_cast<float>(j);
      const PlanePoint q = control_to_plane(space, u, v);
      if (is_reachable(a, space, q) && u * u + v * v < best) {
        best = u * u + v * v;
        p = q;
      }
    }
  return p;
}

TEST(Character, ControlAndTargetsAllocateNothingAndAimWhereTheyReport) {
  const Asset& a = walk().asset;
  const ParameterSpace* space = find_parameter_space(a, 0);
  ASSERT_NE(space, nullptr) << "the compiler parameterizes the walk";
  auto ch = Character::create(a);
  ASSERT_TRUE(ch);
  EXPECT_FALSE(ch->set_control(NAN, 0.0f));
  EXPECT_FALSE(ch->set_target({NAN, 0.0f, 0.0f}));
  std::uint64_t resolved = 0;
  test::start_counting_allocations();
  for (int f = 0; f < 5000; ++f) {
    // The stick moves every frame; a target now and then.
    const float t = 0.01f * static_cast<float>(f);
    if (!ch->set_control(std::sin(t), std::cos(0.7f * t))) break;
    if (f % 40 == 0) {
      const Vec3 at = ch->root().translation + Vec3{0.2f, 0.0f, 0.8f};
      // Every other target knows the one after it (the look-ahead's search).
      auto r = f % 80 == 0 ? ch->set_target(at) : ch->set_target(at, at + Vec3{0.8f, 0.0f, 0.6f});
      if (!r) break;
    }
    ch->update(1.0f / 30.0f);
    ch->forward_kinematics();
    if (ch->target_report().resolved) resolved = ch->target_report().edge_serial;
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0);
  EXPECT_GT(resolved, 10u);
  // A reachable target, aimed at the very start: the report expects the
  // target itself, and the step ends there.
  auto fresh = Character::create(a);
  ASSERT_TRUE(fresh);
  const PlanePoint p = reachable_point_nearest_the_middle(a, *space);
  ASSERT_TRUE(is_reachable(a, *space, p));
  const Vec3 target = plane_to_position(*space, p);
  auto report = fresh->set_target(target, true);
  ASSERT_TRUE(report);
  // Reachable: the corrected aim lands on the target (a millimetre per
  // metre of height), and `expected` is that landing.
  EXPECT_LT(report->outside, 1e-3f * a.height());
  EXPECT_LT(
      length(Vec3{report->expected.x, 0.0f, report->expected.z} - Vec3{target.x, 0.0f, target.z}),
      2e-3f * a.height());
  for (int f = 0; f < 1000 && fresh->edges_started() == 1; ++f) {
    const Vec3 before = fresh->root().translation;
    fresh->update(1.0f / 30.0f);
    if (fresh->edges_started() != 1) {
      // Between the last frame of the step and the first of the next.
      EXPECT_LT(length(Vec3{before.x, target.y, before.z} - target), 0.06f * a.height());
    }
  }
  // Where the step really ended: on the target, and where the run time said.
  EXPECT_LT(length(fresh->edge_start_position() - Vec3{target.x, 0.0f, target.z}),
            3e-3f * a.height());
  EXPECT_LT(
      length(fresh->edge_start_position() - Vec3{report->expected.x, 0.0f, report->expected.z}),
      1e-3f * a.height());
}

// A target aimed knowing the one after it (set_target with then_point):
// when the next one is in reach from the plain landing nothing changes;
// when it is not (a sharp turn after the step), the landing trades a
// little distance from this target for a heading from which the next edge
// gets nearer the next one, and its cost (squared distance from the target
// plus the next edge's squared miss) is below the plain landing's.
TEST(Character, ATargetAimedWithTheNextInMindKeepsTheNextInReach) {
  const Asset& a = walk().asset;
  const ParameterSpace* space = find_parameter_space(a, 0);
  ASSERT_NE(space, nullptr);
  ASSERT_EQ(a.fat_edges()[0].to_hub, a.fat_edges()[0].from_hub) << "the walk loops on edge 0";
  const Vec3 target = plane_to_position(*space, reachable_point_nearest_the_middle(a, *space));
  // How far the next edge (edge 0 again) misses `then`, seen from where
  // and with the heading the report expects the step to end.
  auto next_miss = [&](const TargetReport& r, Vec3 then) {
    const float c = std::cos(r.expected_heading), s = std::sin(r.expected_heading);
    const Vec3 d = then - r.expected;
    const Vec3 seen{c * d.x - s * d.z, space->origin.y, s * d.x + c * d.z};
    const PlanePoint q = position_to_plane(*space, seen);
    if (is_reachable(a, *space, q)) return 0.0f;
    float u, v, miss;
    PlanePoint landing;
    aim(a, *space, q, u, v, landing, miss);
    return miss;
  };
  auto floor_distance = [](Vec3 x, Vec3 y) { return std::hypot(x.x - y.x, x.z - y.z); };
  // The same step again from the landing: in reach.
  auto plain_character = Character::create(a);
  ASSERT_TRUE(plain_character);
  auto plain = plain_character->set_target(target, true);
  ASSERT_TRUE(plain);
  auto from_landing = [&](float turn, Vec3 step) {
    const float h = plain->expected_heading + turn;
    return plain->expected + Vec3{std::cos(h) * step.x + std::sin(h) * step.z, 0.0f,
                                  -std::sin(h) * step.x + std::cos(h) * step.z};
  };
  const Vec3 again = from_landing(0.0f, {target.x, 0.0f, target.z});
  ASSERT_EQ(next_miss(*plain, again), 0.0f);
  auto ahead_character = Character::create(a);
  ASSERT_TRUE(ahead_character);
  auto same = ahead_character->set_target(target, again, true);
  ASSERT_TRUE(same);
  EXPECT_EQ(same->u, plain->u);
  EXPECT_EQ(same->v, plain->v);
  EXPECT_FALSE(ahead_character->set_target(target, {0.0f, NAN, 0.0f}, true));
  // A sharp turn to the left after the step: out of the next edge's reach.
  const Vec3 sharp = from_landing(1.4f, {0.0f, 0.0f, 0.8f * std::hypot(target.x, target.z)});
  const float plain_miss = next_miss(*plain, sharp);
  ASSERT_GT(plain_miss, 0.05f * a.height()) << "the turn is out of reach";
  auto turned_character = Character::create(a);
  ASSERT_TRUE(turned_character);
  auto turned = turned_character->set_target(target, sharp, true);
  ASSERT_TRUE(turned);
  const float plain_cost =
      std::pow(floor_distance(plain->expected, target), 2.0f) + plain_miss * plain_miss;
  const float turned_miss = next_miss(*turned, sharp);
  const float turned_cost =
      std::pow(floor_distance(turned->expected, target), 2.0f) + turned_miss * turned_miss;
  std::printf(
      "next target %.3f m out of reach: plain landing %.3f m from the target, next "
      "miss %.3f m; aimed ahead %.3f m, next miss %.3f m, heading %+.1f deg more\n",
      plain_miss, floor_distance(plain->expected, target), plain_miss,
      floor_distance(turned->expected, target), turned_miss,
      (turned->expected_heading - plain->expected_heading) * 57.2958f);
  EXPECT_LT(turned_miss, plain_miss);
  EXPECT_LT(turned_cost, 0.9f * plain_cost);
  EXPECT_GT(turned->expected_heading, plain->expected_heading) << "it turns toward the next";
  // Played: the step ends where the report said, heading included.
  for (int f = 0; f < 1000 && turned_character->edges_started() == 1; ++f)
    turned_character->update(1.0f / 30.0f);
  EXPECT_LT(floor_distance(turned_character->edge_start_position(), turned->expected),
            1e-3f * a.height());
  EXPECT_NEAR(turned_character->edge_start_heading(), turned->expected_heading, 1e-3f);
}

TEST(Character, NegativeWeightsOnlyWhenAllowedAndTimeStillMoves) {
  const Asset& a = walk().asset;
  const int members = a.fat_edges()[0].member_count;
  std::vector<float> w(static_cast<std::size_t>(members), 0.0f);
  w[0] = 1.3f;
  w[1] = -0.3f;
  auto plain = Character::create(a);
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->set_weights(0, w));
  CharacterOptions o;
  o.max_negative_weight = 0.5f;
  auto ch = Character::create(a, o);
  ASSERT_TRUE(ch);
  ASSERT_TRUE(ch->set_weights(0, w));
  w[1] = -0.6f;
  EXPECT_FALSE(ch->set_weights(0, w));
  o.max_negative_weight = 2.0f;
  EXPECT_FALSE(Character::create(a, o));
  for (int f = 0; f < 300; ++f) {
    ch->update(1.0f / 30.0f);
    EXPECT_GT(ch->reference_speed(), 0.0f);
  }
  EXPECT_GT(ch->edges_started(), 3u);
  EXPECT_TRUE(is_finite(ch->root().translation));
}

TEST(Character, CrossesHubsWithoutAPop) {
  // With inertialization the largest frame-to-frame change of any joint
  // stays within the source's own; without it the hub mismatch shows.
  const test::CompiledCorpus& c = walk();
  auto largest_step = [&](float halflife) {
    auto ch = Character::create(c.asset, {.inertialization_halflife = halflife});
    EXPECT_TRUE(ch);
    std::uint64_t rng = 3;
    std::vector<Quat> prev(ch->local_rotations().begin(), ch->local_rotations().end());
    double worst = 0.0;
    std::uint64_t seen = ch->edges_started();
    for (int f = 0; f < 30 * 60; ++f) {
      ch->update(1.0f / 30.0f);
      if (ch->edges_started() != seen) {
        seen = ch->edges_started();
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        std::vector<float> w(static_cast<std::size_t>(c.asset.fat_edges()[0].member_count), 0.0f);
        w[(rng >> 33) % w.size()] = 1.0f;
        EXPECT_TRUE(ch->set_weights_at_next_start(0, w));
      }
      for (int j = 1; j < c.asset.joint_count(); ++j)
        worst = std::max(worst,
                         double(angle_between(prev[static_cast<std::size_t>(j)],
                                              ch->local_rotations()[static_cast<std::size_t>(j)])));
      std::copy(ch->local_rotations().begin(), ch->local_rotations().end(), prev.begin());
    }
    return worst;
  };
  double source = 0.0;
  for (const Motion& m : c.clips)
    for (int f = 0; f + 1 < m.frame_count; ++f)
      for (int j = 1; j < m.joint_count(); ++j)
        source = std::max(
            source, double(angle_between(m.frame_rotations(f)[static_cast<std::size_t>(j)],
                                         m.frame_rotations(f + 1)[static_cast<std::size_t>(j)])));
  const double smooth = largest_step(0.05f);
  const double off = largest_step(0.0f);
  std::printf("largest joint step: source %.4f rad, inertialized %.4f rad, off %.4f rad\n", source,
              smooth, off);
  EXPECT_LE(smooth, source * 1.05);
  // Switched off, the hub mismatch shows: measured 0.57 rad against 0.42
  // inertialized and 0.42 in the source.
  EXPECT_GT(off, 1.2 * smooth);
  EXPECT_GT(off, 1.2 * source);
}

// Root motion as an engine uses it: an engine transform moved by each
// update's root_motion(), and teleported with set_root() as the character
// is, stays on the character's own floor position and heading.
TEST(Character, RootMotionSummedIsWhereTheCharacterIs) {
  const test::CompiledCorpus& c = walk();
  auto ch =
      Character::create(c.asset, {.start_position = {1.0f, 0.0f, -2.0f}, .start_heading = 0.5f});
  ASSERT_TRUE(ch);
  EXPECT_EQ(ch->root_motion().translation.x, 0.0f);
  EXPECT_EQ(ch->root_motion().yaw, 0.0f);
  Vec3 engine{1.0f, 0.0f, -2.0f};
  float engine_heading = 0.5f;
  double walked = 0.0, worst = 0.0, worst_yaw = 0.0;
  std::uint64_t rng = 9;
  for (int f = 0; f < 30 * 40; ++f) {
    if (f % 301 == 150) {  // the engine corrects its capsule now and then
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      engine = {float((rng >> 40) % 100) * 0.1f - 5.0f, 0.0f, float((rng >> 20) % 100) * 0.1f};
      engine_heading = float((rng >> 33) % 628) * 0.01f - 3.14f;
      ASSERT_TRUE(ch->set_root(engine, engine_heading));
    }
    ch->update(1.0f / 30.0f);
    const RootMotion& m = ch->root_motion();
    EXPECT_EQ(m.translation.y, 0.0f);
    // The displacement in the frame the update started in.
    const float co = std::cos(engine_heading), si = std::sin(engine_heading);
    engine.x += co * m.translation.x + si * m.translation.z;
    engine.z += -si * m.translation.x + co * m.translation.z;
    engine_heading += m.yaw;
    walked += double(length(m.translation));
    const Vec3 at = ch->root().translation;
    worst = std::max(worst, double(std::hypot(at.x - engine.x, at.z - engine.z)));
    worst_yaw = std::max(
        worst_yaw,
        double(std::fabs(std::remainder(ch->heading() - engine_heading, 2.0f * 3.14159265f))));
  }
  std::printf("root motion: %.1f m walked, engine transform off by %.2g m and %.2g rad at most\n",
              walked, worst, worst_yaw);
  EXPECT_GT(walked, 30.0);  // it walked (about 1 m/s for 40 s)
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_yaw, 1e-4);
  EXPECT_FALSE(ch->set_root({std::nanf(""), 0.0f, 0.0f}, 0.0f));
  EXPECT_FALSE(ch->set_root({}, INFINITY));
}

// set_root() moves the character rigidly: the pose does not pop, and from
// then on it plays what an unmoved twin plays, carried by the same floor
// motion, planted feet included.
TEST(Character, SetRootTeleportsWithoutAPop) {
  const test::CompiledCorpus& c = walk();
  auto a = Character::create(c.asset);
  auto b = Character::create(c.asset);
  ASSERT_TRUE(a && b);
  const int joints = c.asset.joint_count();
  std::vector<float> w(static_cast<std::size_t>(c.asset.fat_edges()[0].member_count), 0.0f);
  for (int f = 0; f < 100; ++f) {
    a->update(1.0f / 30.0f);
    b->update(1.0f / 30.0f);
  }
  ASSERT_TRUE(a->foot_planted(0) || a->foot_planted(1));
  const Vec3 from{a->root().translation.x, 0.0f, a->root().translation.z};
  const Vec3 to{-7.0f, 0.0f, 3.0f};
  const float turn = 2.0f;
  ASSERT_TRUE(b->set_root(to, a->heading() + turn));
  for (int j = 1; j < joints; ++j) {  // the very same local pose
    const Quat qa = a->local_rotations()[static_cast<std::size_t>(j)];
    const Quat qb = b->local_rotations()[static_cast<std::size_t>(j)];
    EXPECT_TRUE(qa.w == qb.w && qa.x == qb.x && qa.y == qb.y && qa.z == qb.z) << "joint " << j;
  }
  const float co = std::cos(turn), si = std::sin(turn);
  const auto place = [&](Vec3 p) {
    const Vec3 d = p - from;
    return Vec3{co * d.x + si * d.z, d.y, -si * d.x + co * d.z} + to;
  };
  double worst = 0.0, worst_motion = 0.0;
  std::uint64_t seen = a->edges_started();
  std::uint64_t rng = 5;
  for (int f = 0; f < 30 * 20; ++f) {
    if (a->edges_started() != seen) {  // both get the same new mix at each hub
      seen = a->edges_started();
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      std::fill(w.begin(), w.end(), 0.0f);
      w[(rng >> 33) % w.size()] = 1.0f;
      w[(rng >> 40) % w.size()] += 0.5f;
      ASSERT_TRUE(a->set_weights_at_next_start(0, w));
      ASSERT_TRUE(b->set_weights_at_next_start(0, w));
    }
    a->update(1.0f / 30.0f);
    b->update(1.0f / 30.0f);
    const auto wa = a->forward_kinematics();
    const auto wb = b->forward_kinematics();
    for (int j = 0; j < joints; ++j)
      worst = std::max(worst, double(length(place(wa[static_cast<std::size_t>(j)].translation) -
                                            wb[static_cast<std::size_t>(j)].translation)));
    worst_motion = std::max(
        worst_motion, double(length(a->root_motion().translation - b->root_motion().translation)));
  }
  std::printf("set_root: twin's joints %.2g m from the moved character's, root motion %.2g m\n",
              worst, worst_motion);
  EXPECT_LT(worst, 2e-4);         // float rounding (2.6e-5 m measured) of positions metres away
  EXPECT_LT(worst_motion, 5e-5);  // 2.9e-6 m measured: the same step, turned by other sin/cos
}

// Events: every edge start, hub, action, resolved target and clamped control
// is reported once, in order, with the time within the frame it happened.
TEST(Character, EventsSayWhatHappenedAndWhenInTheFrame) {
  const Asset& a = walk().asset;
  auto ch = Character::create(a);
  ASSERT_TRUE(ch);
  const float dt = 1.0f / 30.0f;
  ch->update(dt);
  ASSERT_FALSE(ch->events().empty());
  const Event& first = ch->events()[0];  // create()'s, kept for the first update
  EXPECT_EQ(first.type, EventType::kEdgeStarted);
  EXPECT_EQ(first.time, 0.0f);
  EXPECT_EQ(first.edge_serial, 1u);
  EXPECT_EQ(first.fat_edge, ch->fat_edge());
  EXPECT_EQ(first.member_count, 1);  // the reference member alone, by default
  EXPECT_EQ(first.weights[0], 1.0f);

  std::uint64_t starts = 1, hubs = 0, actions = 0, resolved = 0, clamped = 0;
  std::uint64_t action_serial = 0;
  std::vector<float> w(static_cast<std::size_t>(a.fat_edges()[0].member_count), 0.0f);
  for (int f = 0; f < 30 * 120; ++f) {
    const int phase = (f / 600) % 3;  // weights, then a target now and then, then a stick
    if (phase == 0 && f % 90 == 0) {
      std::fill(w.begin(), w.end(), 0.0f);
      for (std::size_t i = 0; i < w.size(); i += 1 + static_cast<std::size_t>(f % 3)) w[i] = 1.0f;
      ASSERT_TRUE(ch->set_weights_at_next_start(0, w));
    }
    if (f % 200 == 0) {
      ASSERT_TRUE(ch->queue_action(0));
    }
    if (phase == 1 && f % 45 == 0) {
      ASSERT_TRUE(ch->set_target(ch->root().translation + Vec3{0.1f, 0.0f, 0.7f}));
    }
    const float stick = f % 600 < 300 ? 0.2f : 3.0f;  // 3: clamped to the box
    if (phase == 2) {
      ASSERT_TRUE(ch->set_control(stick, 0.0f));
    } else {
      ch->clear_control();
    }
    const std::uint64_t before = ch->edges_started();
    const double clock_before = ch->time();
    // Now and then a long frame that crosses several hubs.
    const float step = f % 500 == 499 ? 0.9f : dt;
    ch->update(step);
    EXPECT_EQ(ch->events_dropped(), 0);
    float last_time = 0.0f;
    const Event* last_start = nullptr;
    for (std::size_t k = 0; k < ch->events().size(); ++k) {
      const Event& e = ch->events()[k];
      EXPECT_GE(e.time, last_time);
      EXPECT_LE(e.time, step);
      last_time = e.time;
      switch (e.type) {
        case EventType::kHubReached:
          ++hubs;
          EXPECT_EQ(e.hub, a.fat_edges()[static_cast<std::size_t>(e.fat_edge)].to_hub);
          ASSERT_LT(k + 1, ch->events().size());  // an edge starts at once
          break;
        case EventType::kActionStarted:
          ++actions;
          action_serial = e.edge_serial;
          break;
        case EventType::kEdgeStarted: {
          ++starts;
          EXPECT_EQ(e.edge_serial, starts);
          EXPECT_EQ(e.hub, a.fat_edges()[static_cast<std::size_t>(e.fat_edge)].from_hub);
          ASSERT_GE(k, 1u);
          EXPECT_TRUE(ch->events()[k - 1].type == EventType::kHubReached ||
                      ch->events()[k - 1].type == EventType::kActionStarted);
          float sum = 0.0f;
          for (int m = 0; m < std::min(e.member_count, kEventMembers); ++m) {
            sum += e.weights[static_cast<std::size_t>(m)];
            if (m > 0) {
              EXPECT_GE(e.weights[static_cast<std::size_t>(m - 1)],
                        e.weights[static_cast<std::size_t>(m)]);
            }
          }
          EXPECT_LE(sum, 1.0f + 1e-5f);
          if (e.member_count <= kEventMembers) {
            EXPECT_NEAR(sum, 1.0f, 1e-5f);
          }
          last_start = &e;
          break;
        }
        case EventType::kTargetResolved:
          ++resolved;
          EXPECT_EQ(e.edge_serial, ch->target_report().edge_serial);
          EXPECT_GE(e.outside, 0.0f);
          break;
        case EventType::kControlClamped:
          EXPECT_EQ(phase, 2);
          if (stick > 1.0f) {
            ++clamped;
            EXPECT_EQ(e.u, 1.0f);
          }
          break;
      }
    }
    EXPECT_EQ(ch->edges_started() - before,
              static_cast<std::uint64_t>(
                  std::count_if(ch->events().begin(), ch->events().end(),
                                [](const Event& e) { return e.type == EventType::kEdgeStarted; })));
    if (last_start) {  // the time within the frame is the edge's start time
      EXPECT_NEAR(clock_before + double(last_start->time), ch->edge_start_time(), 1e-6);
    }
  }
  std::printf("events: %llu edges started, %llu hubs, %llu actions, %llu targets, %llu clamped\n",
              static_cast<unsigned long long>(starts), static_cast<unsigned long long>(hubs),
              static_cast<unsigned long long>(actions), static_cast<unsigned long long>(resolved),
              static_cast<unsigned long long>(clamped));
  EXPECT_EQ(starts, ch->edges_started());
  EXPECT_EQ(hubs + 1, starts);
  EXPECT_GE(actions, 10u);
  EXPECT_GT(action_serial, 0u);
  EXPECT_GE(resolved, 10u);
  EXPECT_GE(clamped, 10u);
}

// On a graph of two hubs, an action queued for the hub the current edge
// does not go to waits there, through the other hub, and starts at the
// first arrival at its own hub.
TEST(Character, QueuedActionsStartAtTheNextHubAndErrorsAreRefused) {
  static const test::CompiledCorpus two = test::two_hub_walk_asset();
  const Asset& a = two.asset;
  ASSERT_EQ(a.hubs().size(), 2u);
  std::array<std::vector<int>, 2> leaving;
  for (std::size_t f = 0; f < a.fat_edges().size(); ++f)
    leaving[static_cast<std::size_t>(a.fat_edges()[f].from_hub)].push_back(static_cast<int>(f));
  ASSERT_FALSE(leaving[0].empty());
  ASSERT_FALSE(leaving[1].empty());

  auto ch = Character::create(a, {.start_hub = 0});
  ASSERT_TRUE(ch);
  ASSERT_EQ(ch->hub(), 0);
  const int first_stop = a.fat_edges()[static_cast<std::size_t>(ch->fat_edge())].to_hub;
  const int action_hub = 1 - first_stop;
  // The smallest edge leaving that hub: not what plays there by default
  // (the largest) whenever there is a choice.
  std::vector<int> candidates = leaving[static_cast<std::size_t>(action_hub)];
  std::sort(candidates.begin(), candidates.end(), [&](int x, int y) {
    return a.fat_edges()[static_cast<std::size_t>(x)].member_count <
           a.fat_edges()[static_cast<std::size_t>(y)].member_count;
  });
  const int action = candidates.front();
  // A newer request replaces an older one.
  ASSERT_TRUE(ch->queue_action(leaving[static_cast<std::size_t>(first_stop)].front()));
  ASSERT_TRUE(ch->queue_action(action));
  EXPECT_EQ(ch->queued_action(), action);

  int hubs_passed = 0;
  bool started = false;
  for (int f = 0; f < 30 * 30 && !started; ++f) {
    ch->update(1.0f / 30.0f);
    for (const Event& e : ch->events()) {
      if (e.type == EventType::kHubReached && !started) {
        ++hubs_passed;
        // Passing the other hub leaves the action queued.
        if (e.hub != action_hub) {
          EXPECT_EQ(ch->queued_action(), action);
        }
      }
      if (e.type == EventType::kActionStarted) {
        EXPECT_EQ(e.fat_edge, action);
        EXPECT_EQ(e.hub, action_hub);
        started = true;
      }
    }
  }
  ASSERT_TRUE(started) << "the queued action never started in 30 s";
  std::printf("%zu fat edges; action %d from hub %d started after %d hubs\n", a.fat_edges().size(),
              action, action_hub, hubs_passed);
  EXPECT_GE(hubs_passed, 2);  // the other hub first, then its own
  EXPECT_EQ(ch->queued_action(), -1);
  EXPECT_EQ(ch->hub(), action_hub);
  EXPECT_EQ(ch->fat_edge(), action);
  // -1 clears a request.
  ASSERT_TRUE(ch->queue_action(action));
  ASSERT_TRUE(ch->queue_action(-1));
  EXPECT_EQ(ch->queued_action(), -1);

  // Errors change nothing.
  EXPECT_FALSE(ch->queue_action(static_cast<int>(a.fat_edges().size())));
  const std::size_t members = static_cast<std::size_t>(a.fat_edges()[0].member_count);
  EXPECT_FALSE(ch->set_weights(0, std::vector<float>(members + 1, 1.0f)));  // wrong count
  std::vector<float> w(members, 0.0f);
  EXPECT_FALSE(ch->set_weights(0, w));  // all zero
  w[0] = -1.0f;
  EXPECT_FALSE(ch->set_weights(0, w));
  w[0] = std::nanf("");
  EXPECT_FALSE(ch->set_weights(0, w));
  // An edge that leaves the other hub is no default for this one.
  EXPECT_FALSE(ch->set_default_action(first_stop, action));
  EXPECT_TRUE(ch->set_default_action(action_hub, action));
  // Bad options are option errors naming their field.
  auto refused = [&](const CharacterOptions& o, const char* field) {
    auto c = Character::create(a, o);
    ASSERT_FALSE(c) << field;
    EXPECT_EQ(c.error().code, ErrorCode::kInvalidArgument) << c.error().message;
    EXPECT_EQ(c.error().field, field) << c.error().message;
  };
  refused({.start_hub = 3}, "start_hub");
  refused({.start_edge = 99}, "start_edge");
  refused({.inertialization_halflife = -1.0f}, "inertialization_halflife");
  refused({.inertialization_acceleration = -0.5f}, "inertialization_acceleration");
  refused({.inertialization_acceleration = std::nanf("")}, "inertialization_acceleration");
  refused({.blend_iterations = kMaxBlendIterations + 1}, "blend_iterations");
  refused({.control_halflife = std::nanf("")}, "control_halflife");
  refused({.max_negative_weight = 2.0f}, "max_negative_weight");
  refused({.foot_plant_halflife = 0.0f}, "foot_plant_halflife");
  refused({.foot_unlock_distance = -1.0f}, "foot_unlock_distance");
  refused({.foot_knee_rate = 0.0f}, "foot_knee_rate");
  refused({.start_heading = std::numeric_limits<float>::infinity()}, "start_position");
  const Status bad_weights = ch->set_weights(0, w);
  ASSERT_FALSE(bad_weights);
  EXPECT_EQ(bad_weights.error().code, ErrorCode::kInvalidArgument);
  // A huge or NaN step is clamped, never walks without bound.
  ch->update(1e30f);
  ch->update(std::nanf(""));
  EXPECT_TRUE(is_finite(ch->root().translation));
}

// Any finite heading is a heading: far outside (-pi, pi] it is reduced
// exactly, not to whatever a float product leaves of it.
TEST(Character, SetRootTakesAnyFiniteHeading) {
  auto ch = Character::create(walk().asset);
  ASSERT_TRUE(ch);
  for (const float heading : {1e30f, -3e12f, 1000.25f, 7.0f, -3.14159274f}) {
    SCOPED_TRACE(heading);
    ASSERT_TRUE(ch->set_root({2.0f, 0.0f, 1.0f}, heading));
    const double expected = std::remainder(static_cast<double>(heading), 2.0 * M_PI);
    EXPECT_GT(ch->heading(), -3.1416f);
    EXPECT_LE(ch->heading(), 3.1416f);
    // The same direction (to float precision of the reduced angle).
    EXPECT_NEAR(std::cos(ch->heading()), std::cos(expected), 1e-5);
    EXPECT_NEAR(std::sin(ch->heading()), std::sin(expected), 1e-5);
    for (int f = 0; f < 30; ++f) ch->update(1.0f / 30.0f);
    EXPECT_TRUE(is_finite(ch->root().translation));
  }
  EXPECT_FALSE(ch->set_root({0.0f, 0.0f, 0.0f}, std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(ch->set_root({std::nanf(""), 0.0f, 0.0f}, 0.0f));
}

TEST(Crowd, UpdatesEveryCharacterAsAloneWouldOnAnyThreadCount) {
  const Asset& a = walk().asset;
  auto make = [&](int n) {
    std::vector<Character> v;
    for (int i = 0; i < n; ++i) {
      CharacterOptions o;
      o.start_heading = 0.1f * static_cast<float>(i);
      auto ch = Character::create(a, o);
      EXPECT_TRUE(ch);
      v.push_back(std::move(*ch));
    }
    return v;
  };
  Crowd one(make(77), 1), many(make(77), 3), ranged(make(77), 1);
  std::vector<Character> alone = make(77);
  for (int f = 0; f < 200; ++f) {
    const float dt = 1.0f / 30.0f + 0.001f * static_cast<float>(f % 5);
    one.update(dt);
    many.update(dt);
    for (Character& c : alone) c.update(dt);
    // An engine's job system: two disjoint ranges on two threads at once.
    std::thread job([&] { ranged.update_range(0, 40, dt); });
    ranged.update_range(40, 37, dt);
    job.join();
  }
  // The whole state an engine reads, bit for bit: every joint's rotation,
  // the root, the heading, the clock, the edge, its weights, the root motion
  // and the world transforms.
  auto same_bits = [](auto x, auto y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
  };
  const std::size_t joints = static_cast<std::size_t>(a.joint_count());
  std::vector<Transform> world_alone(joints), world_crowd(joints);
  for (const Crowd* crowd : {&one, &many, &ranged})
    for (std::size_t i = 0; i < alone.size(); ++i) {
      SCOPED_TRACE(::testing::Message()
                   << "character " << i << " of the crowd on " << crowd->threads() << " thread(s)");
      const Character& c = crowd->characters()[i];
      const Character& s = alone[i];
      EXPECT_TRUE(same_bits(c.local_rotations(), s.local_rotations()));
      const Transform rc = c.root(), rs = s.root();
      EXPECT_TRUE(same_bits(std::span(&rc, 1), std::span(&rs, 1)));
      EXPECT_EQ(std::bit_cast<std::uint32_t>(c.heading()),
                std::bit_cast<std::uint32_t>(s.heading()));
      EXPECT_EQ(c.time(), s.time());
      EXPECT_EQ(c.edges_started(), s.edges_started());
      EXPECT_EQ(c.fat_edge(), s.fat_edge());
      EXPECT_EQ(std::bit_cast<std::uint32_t>(c.reference_frame()),
                std::bit_cast<std::uint32_t>(s.reference_frame()));
      EXPECT_TRUE(same_bits(c.active_member_indices(), s.active_member_indices()));
      EXPECT_TRUE(same_bits(c.active_member_weights(), s.active_member_weights()));
      const RootMotion mc = c.root_motion(), ms = s.root_motion();
      EXPECT_TRUE(same_bits(std::span(&mc, 1), std::span(&ms, 1)));
      c.forward_kinematics(world_crowd);
      s.forward_kinematics(world_alone);
      EXPECT_TRUE(same_bits(std::span<const Transform>(world_crowd),
                            std::span<const Transform>(world_alone)));
    }
  EXPECT_EQ(many.threads(), 3);
}

}  // namespace
}  // namespace fg::rt
