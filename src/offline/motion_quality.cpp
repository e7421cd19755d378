#include "fatgraph/offline/motion_quality.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/offline/foot_contacts.h"

namespace fg {

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(v.size() - 1), p * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

bool is_ancestor(const Skeleton& s, int a, int b) {  // a above b (or equal)
  for (int j = b; j >= 0; j = s.parents[static_cast<std::size_t>(j)])
    if (j == a) return true;
  return false;
}

// Every joint's world position per frame (frame-major) and its mean height
// over the frames: what the feet, contacts and knees are found from.
struct WorldPositions {
  std::vector<Vec3> pos;
  std::vector<double> mean_y;
  int joints = 0;
  Vec3 at(int f, int j) const {
    return pos[static_cast<std::size_t>(f) * static_cast<std::size_t>(joints) +
               static_cast<std::size_t>(j)];
  }
};

WorldPositions world_positions(const Motion& m) {
  WorldPositions w;
  w.joints = m.joint_count();
  const auto joints = static_cast<std::size_t>(w.joints);
  w.pos.resize(static_cast<std::size_t>(m.frame_count) * joints);
  std::vector<Transform> scratch(joints);
  global_positions(m, w.pos, scratch);
  w.mean_y.assign(joints, 0.0);
  for (int f = 0; f < m.frame_count; ++f)
    for (int j = 0; j < w.joints; ++j) w.mean_y[static_cast<std::size_t>(j)] += w.at(f, j).y;
  return w;
}

}  // namespace

MotionQuality measure_quality(const Motion& m) {
  MotionQuality q;
  q.frames = m.frame_count;
  q.seconds = m.duration();
  const int joints = m.joint_count();
  for (const Quat& r : m.rotations)
    if (!std::isfinite(r.w) || !std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z))
      ++q.nan_values;
  for (const Vec3& t : m.translations)
    if (!is_finite(t)) ++q.nan_values;
  if (m.frame_count < 3 || joints < 1 || q.nan_values > 0) return q;
  q.height = measure_height(m);
  const double fps = m.fps();

  const WorldPositions world = world_positions(m);
  auto at = [&](int f, int j) { return world.at(f, j); };
  const std::vector<double>& mean_y = world.mean_y;  // sums: only their order counts

  // Feet: the lowest joint on average and the lowest one on another branch.
  int a = 0;
  for (int j = 1; j < joints; ++j)
    if (mean_y[static_cast<std::size_t>(j)] < mean_y[static_cast<std::size_t>(a)]) a = j;
  int b = -1;
  for (int j = 0; j < joints; ++j) {
    if (is_ancestor(m.skeleton, a, j) || is_ancestor(m.skeleton, j, a)) continue;
    if (b < 0 || mean_y[static_cast<std::size_t>(j)] < mean_y[static_cast<std::size_t>(b)]) b = j;
  }
  q.foot_joints[0] = a;
  q.foot_joints[1] = b;
  const double h = q.height > 0.0 ? q.height : 1.0;
  double skate = 0.0;
  long contacts = 0, foot_frames = 0;
  for (int foot : {a, b}) {
    if (foot < 0) continue;
    std::vector<double> ys;
    for (int f = 0; f < m.frame_count; ++f) ys.push_back(at(f, foot).y);
    const double floor = percentile(ys, 0.05);
    for (int f = 1; f + 1 < m.frame_count; ++f) {
      const Vec3 d = at(f + 1, foot) - at(f - 1, foot);
      const double speed3 = length(d) * fps / 2.0;
      const double speed_h = std::hypot(d.x, d.z) * fps / 2.0;
      ++foot_frames;
      if (at(f, foot).y - floor < 0.025 * h && speed3 < 0.5 * h) {
        ++contacts;
        skate += speed_h;
      }
    }
  }
  q.contact_fraction =
      foot_frames ? static_cast<double>(contacts) / static_cast<double>(foot_frames) : 0.0;
  q.foot_skating = contacts ? skate / static_cast<double>(contacts) / h : 0.0;

  // Rotation steps and accelerations: ω_f = log(q_{f+1} q_f⁻¹) per frame.
  std::vector<double> steps, accels;
  for (int f = 0; f + 1 < m.frame_count; ++f) {
    double worst_step = 0.0, worst_acc = 0.0;
    for (int j = 0; j < joints; ++j) {
      const Quat q0 = m.frame_rotations(f)[static_cast<std::size_t>(j)];
      const Quat q1 = m.frame_rotations(f + 1)[static_cast<std::size_t>(j)];
      const Vec3 w1 = rotation_vector(q1 * conjugate(q0));
      worst_step = std::max(worst_step, static_cast<double>(length(w1)));
      if (f + 2 < m.frame_count) {
        const Quat q2 = m.frame_rotations(f + 2)[static_cast<std::size_t>(j)];
        const Vec3 w2 = rotation_vector(q2 * conjugate(q1));
        worst_acc = std::max(worst_acc, static_cast<double>(length(w2 - w1)) * fps * fps);
      }
    }
    steps.push_back(worst_step);
    if (f + 2 < m.frame_count) accels.push_back(worst_acc);
  }
  q.max_rotation_step = *std::max_element(steps.begin(), steps.end());
  q.p99_rotation_step = percentile(steps, 0.99);
  q.max_angular_acceleration =
      accels.empty() ? 0.0 : *std::max_element(accels.begin(), accels.end());
  q.p99_angular_acceleration = percentile(accels, 0.99);

  double speed_sum = 0.0;
  for (int f = 0; f + 1 < m.frame_count; ++f) {
    const Vec3 d = m.root_translation(f + 1) - m.root_translation(f);
    const double s = std::hypot(d.x, d.z) * fps;
    speed_sum += s;
    q.root_speed_max = std::max(q.root_speed_max, s);
  }
  q.root_speed_mean = speed_sum / (m.frame_count - 1);
  return q;
}

AngularProfile angular_profile(const Motion& m) {
  AngularProfile p;
  if (m.frame_count < 3) return p;
  const double fps = m.fps();
  const int joints = m.joint_count();
  std::vector<Vec3> w(static_cast<std::size_t>(joints));
  std::vector<Vec3> previous(static_cast<std::size_t>(joints));
  p.speed.assign(static_cast<std::size_t>(m.frame_count), 0.0);
  p.acceleration.assign(static_cast<std::size_t>(m.frame_count), 0.0);
  for (int f = 0; f + 1 < m.frame_count; ++f) {
    double speed = 0.0, acc = 0.0;
    for (int j = 0; j < joints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      w[u] = rotation_vector(m.frame_rotations(f + 1)[u] * conjugate(m.frame_rotations(f)[u]));
      speed = std::max(speed, static_cast<double>(length(w[u])) * fps);
      if (f > 0) acc = std::max(acc, static_cast<double>(length(w[u] - previous[u])) * fps * fps);
      previous[u] = w[u];
    }
    p.speed[static_cast<std::size_t>(f)] = speed;
    if (f > 0) p.acceleration[static_cast<std::size_t>(f)] = acc;
  }
  p.speed.back() = p.speed[p.speed.size() - 2];
  p.acceleration.front() = p.acceleration[1];
  p.acceleration.back() = p.acceleration[p.acceleration.size() - 2];
  return p;
}

NearFrames largest_near(const AngularProfile& profile, const std::vector<int>& frames, int window) {
  NearFrames n;
  const int count = static_cast<int>(profile.speed.size());
  for (int f : frames)
    for (int k = std::max(0, f - window); k <= std::min(count - 1, f + window); ++k) {
      n.max_speed = std::max(n.max_speed, profile.speed[static_cast<std::size_t>(k)]);
      n.max_acceleration =
          std::max(n.max_acceleration, profile.acceleration[static_cast<std::size_t>(k)]);
    }
  return n;
}

double quantile(std::vector<double> values, double p) { return percentile(std::move(values), p); }

std::vector<double> knee_angle_steps(const Motion& m) {
  std::vector<double> steps;
  const int joints = m.joint_count();
  if (m.frame_count < 2 || joints < 2) return steps;
  const double h = measure_height(m);
  WorldPositions world = world_positions(m);
  auto at = [&](int f, int j) { return world.at(f, j); };
  for (double& v : world.mean_y) v /= m.frame_count;
  const std::vector<double>& mean_y = world.mean_y;
  const std::vector<rt::Leg> legs = find_legs(m.skeleton, mean_y, h);
  if (legs.empty()) return steps;
  auto angle = [&](int f, const rt::Leg& l) {
    const Vec3 a = at(f, l.hip) - at(f, l.knee), b = at(f, l.ankle) - at(f, l.knee);
    const double c = dot(a, b) / std::max(1e-12, static_cast<double>(length(a)) * length(b));
    return std::acos(std::clamp(c, -1.0, 1.0));
  };
  for (int f = 0; f + 1 < m.frame_count; ++f) {
    double worst = 0.0;
    for (const rt::Leg& l : legs) worst = std::max(worst, std::fabs(angle(f + 1, l) - angle(f, l)));
    steps.push_back(worst);
  }
  return steps;
}

}  // namespace fg
