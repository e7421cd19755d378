#include "fatgraph/offline/foot_contacts.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/forward_kinematics.h"

namespace fg {

namespace {

// Bones at least this long (over the body height) are a thigh or a shin.
constexpr double kLongBone = 0.15;
// Planted: this close to the foot's floor and this slow (over the height, per second).
constexpr double kContactHeight = 0.025;
constexpr double kContactSpeed = 0.5;
constexpr double kGapSeconds = 0.07;
constexpr double kShortestPlantSeconds = 0.1;

bool is_ancestor(const Skeleton& s, int a, int b) {  // a above b, or a == b
  for (int j = b; j >= 0; j = s.parents[static_cast<std::size_t>(j)])
    if (j == a) return true;
  return false;
}

double bone(const Skeleton& s, int j) { return length(s.offsets[static_cast<std::size_t>(j)]); }

// The chain above foot joint `contact`, or hip = -1.
rt::Leg leg_above(const Skeleton& s, int contact, double height) {
  rt::Leg leg{-1, -1, -1, contact};
  const auto parent = [&](int j) { return s.parents[static_cast<std::size_t>(j)]; };
  int ankle = contact;
  while (ankle > 0 && bone(s, ankle) < kLongBone * height) ankle = parent(ankle);
  if (ankle <= 0) return leg;
  int knee = parent(ankle);
  while (knee > 0 && bone(s, knee) < kLongBone * height) knee = parent(knee);
  if (knee <= 0) return leg;
  int hip = parent(knee);
  while (hip > 0 && bone(s, hip) < 1e-4 * height) hip = parent(hip);
  if (hip <= 0) return leg;
  leg.hip = hip;
  leg.knee = knee;
  leg.ankle = ankle;
  return leg;
}

}  // namespace

std::vector<rt::Leg> find_legs(const Skeleton& s, std::span<const double> mean_y, double height) {
  const int joints = s.joint_count();
  if (joints < 2 || static_cast<int>(mean_y.size()) != joints || !(height > 0.0)) return {};
  int a = 0;
  for (int j = 1; j < joints; ++j)
    if (mean_y[static_cast<std::size_t>(j)] < mean_y[static_cast<std::size_t>(a)]) a = j;
  int b = -1;
  for (int j = 0; j < joints; ++j) {
    if (is_ancestor(s, a, j) || is_ancestor(s, j, a)) continue;
    if (b < 0 || mean_y[static_cast<std::size_t>(j)] < mean_y[static_cast<std::size_t>(b)]) b = j;
  }
  std::vector<rt::Leg> legs;
  for (int foot : {a, b}) {
    if (foot < 0) continue;
    const rt::Leg leg = leg_above(s, foot, height);
    if (leg.hip < 0) continue;
    // Two feet on one leg chain (a foot below the other's hip) cannot be
    // planted apart.
    bool shared = false;
    for (const rt::Leg& other : legs)
      shared |= is_ancestor(s, other.hip, leg.hip) || is_ancestor(s, leg.hip, other.hip);
    if (!shared) legs.push_back(leg);
  }
  return legs;
}

std::vector<rt::Leg> find_legs(const std::vector<Motion>& takes, double height) {
  if (takes.empty()) return {};
  const Skeleton& s = takes.front().skeleton;
  const auto joints = static_cast<std::size_t>(s.joint_count());
  std::vector<double> sum(joints, 0.0);
  std::vector<Transform> globals(joints);
  long frames = 0;
  for (const Motion& m : takes) {
    if (m.skeleton.joint_count() != s.joint_count()) continue;
    const int step = std::max(1, m.frame_count / 200);  // a few hundred frames a take
    for (int f = 0; f < m.frame_count; f += step) {
      forward_kinematics(m, f, globals);
      for (std::size_t j = 0; j < joints; ++j) sum[j] += globals[j].translation.y;
      ++frames;
    }
  }
  if (frames == 0) return {};
  for (double& v : sum) v /= static_cast<double>(frames);
  std::vector<rt::Leg> legs = find_legs(s, sum, height);
  // Each knee's hinge: the thigh-shin plane's normal in the knee's frame,
  // summed over the same frames (bent poses weigh most: their normal is
  // long, a straight leg's is noise near zero).
  std::vector<Vec3> hinges(legs.size(), Vec3{});
  for (const Motion& m : takes) {
    if (m.skeleton.joint_count() != s.joint_count()) continue;
    const int step = std::max(1, m.frame_count / 200);
    for (int f = 0; f < m.frame_count; f += step) {
      forward_kinematics(m, f, globals);
      for (std::size_t l = 0; l < legs.size(); ++l) {
        const Transform& knee = globals[static_cast<std::size_t>(legs[l].knee)];
        const Vec3 n =
            cross(globals[static_cast<std::size_t>(legs[l].hip)].translation - knee.translation,
                  globals[static_cast<std::size_t>(legs[l].ankle)].translation - knee.translation);
        hinges[l] += rotate(conjugate(knee.rotation), n);
      }
    }
  }
  for (std::size_t l = 0; l < legs.size(); ++l)
    if (length(hinges[l]) > 1e-6f) legs[l].hinge = normalize(hinges[l]);
  return legs;
}

std::vector<std::uint8_t> label_contacts(const Motion& m, std::span<const Vec3> pos,
                                         const rt::Leg& leg, double height) {
  const int n = m.frame_count;
  std::vector<std::uint8_t> planted(static_cast<std::size_t>(std::max(0, n)), 0);
  const auto joints = static_cast<std::size_t>(m.joint_count());
  if (n < 2 || pos.size() != static_cast<std::size_t>(n) * joints || !(height > 0.0))
    return planted;
  auto at = [&](int f) {
    return pos[static_cast<std::size_t>(f) * joints + static_cast<std::size_t>(leg.contact)];
  };
  std::vector<double> ys(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f) ys[static_cast<std::size_t>(f)] = at(f).y;
  std::vector<double> sorted = ys;
  const auto k5 = static_cast<std::size_t>(0.05 * static_cast<double>(n - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k5), sorted.end());
  const double floor = sorted[k5];
  const double fps = m.fps();
  for (int f = 0; f < n; ++f) {
    const int f0 = std::max(0, f - 1), f1 = std::min(n - 1, f + 1);
    const double speed = length(at(f1) - at(f0)) * fps / static_cast<double>(f1 - f0);
    planted[static_cast<std::size_t>(f)] =
        ys[static_cast<std::size_t>(f)] - floor < kContactHeight * height &&
        speed < kContactSpeed * height;
  }
  // Close short gaps, then drop short plants (runs of frames).
  const int gap = static_cast<int>(std::lround(kGapSeconds * fps));
  const int shortest = std::max(1, static_cast<int>(std::lround(kShortestPlantSeconds * fps)));
  auto runs = [&](std::uint8_t value, int longest, std::uint8_t fill) {
    for (int f = 0; f < n;) {
      if (planted[static_cast<std::size_t>(f)] != value) {
        ++f;
        continue;
      }
      int e = f;
      while (e < n && planted[static_cast<std::size_t>(e)] == value) ++e;
      // A gap counts only between plants; a plant counts anywhere.
      const bool inner = value == 1 || (f > 0 && e < n);
      if (inner && e - f <= longest) std::fill(planted.begin() + f, planted.begin() + e, fill);
      f = e;
    }
  };
  runs(0, gap, 1);
  runs(1, shortest - 1, 0);
  return planted;
}

}  // namespace fg
