#include "written_motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fatgraph/core/euler.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg::test {

Motion made_motion(int frames) {
  Motion m;
  m.source = "/somewhere/made_take.bvh";
  m.skeleton.add_joint("Hips", -1, {0, 0.9f, 0}, RotationOrder::kZXY, true);
  m.skeleton.add_joint("Spine", 0, {0, 0.2f, 0.01f}, RotationOrder::kXYZ);
  m.skeleton.add_joint("Head", 1, {0, 0.4f, 0.05f}, RotationOrder::kYZX, true);
  m.skeleton.add_joint("Leg", 0, {0.1f, -0.1f, 0}, RotationOrder::kZYX);
  m.skeleton.end_sites.push_back({2, {0, 0.15f, 0}});
  m.skeleton.end_sites.push_back({3, {0, -0.8f, 0.02f}});
  m.frame_time = 1.0 / 30.0;
  m.resize(frames);
  for (int f = 0; f < frames; ++f) {
    auto r = m.frame_rotations(f);
    const float t = static_cast<float>(f);
    for (int j = 0; j < 4; ++j) {
      const float k = static_cast<float>(j);
      r[j] =
          euler_to_quat({10.0f * k + 7 * t, -9.0f * t, 3.0f * k * t - 40.0f}, RotationOrder::kXYZ);
      // Every other frame stored as -q: the same rotation.
      if (f % 2) r[j] = {-r[j].w, -r[j].x, -r[j].y, -r[j].z};
    }
    m.frame_translations(f)[0] = {0.05f * t, 0.9f + 0.01f * std::sin(t), -0.02f * t};
    m.frame_translations(f)[2] = {0.01f * std::cos(t), 0.4f, 0.05f};
  }
  return m;
}

double worst_position_error(const Motion& source, const Motion& back) {
  const Skeleton& s = source.skeleton;
  const Skeleton& r = back.skeleton;
  // The same skeleton: every joint by name, every end site under the joint
  // of the same name (the k-th of a joint against its k-th).
  EXPECT_EQ(r.joint_count(), s.joint_count()) << "joints read back";
  EXPECT_EQ(r.end_sites.size(), s.end_sites.size()) << "end sites read back";
  std::vector<int> joint_in_back;
  for (const std::string& name : s.names) {
    const auto j = r.find(name);
    EXPECT_TRUE(j) << "joint " << name << " is not read back";
    joint_in_back.push_back(j ? *j : -1);
  }
  auto nth_end_site = [](const Skeleton& k, std::size_t e) {
    int n = 0;
    for (std::size_t i = 0; i < e; ++i) n += k.end_sites[i].joint == k.end_sites[e].joint ? 1 : 0;
    return n;
  };
  std::vector<int> end_in_back;
  for (std::size_t e = 0; e < s.end_sites.size(); ++e) {
    const std::string& parent = s.names[static_cast<std::size_t>(s.end_sites[e].joint)];
    int found = -1;
    for (std::size_t i = 0; i < r.end_sites.size() && found < 0; ++i)
      if (r.names[static_cast<std::size_t>(r.end_sites[i].joint)] == parent &&
          nth_end_site(r, i) == nth_end_site(s, e))
        found = static_cast<int>(i);
    EXPECT_GE(found, 0) << "end site of " << parent << " is not read back";
    end_in_back.push_back(found);
  }
  double worst = 0;
  std::vector<Transform> g(static_cast<std::size_t>(source.joint_count())),
      h(static_cast<std::size_t>(back.joint_count()));
  std::vector<Vec3> ends(s.end_sites.size()), back_ends(r.end_sites.size());
  for (int f = 0; f < std::min(source.frame_count, back.frame_count); ++f) {
    forward_kinematics(source, f, g);
    forward_kinematics(back, f, h);
    end_site_positions(s, g, ends);
    end_site_positions(r, h, back_ends);
    for (std::size_t j = 0; j < joint_in_back.size(); ++j)
      if (joint_in_back[j] >= 0)
        worst = std::max(
            worst,
            static_cast<double>(length(g[j].translation -
                                       h[static_cast<std::size_t>(joint_in_back[j])].translation)));
    for (std::size_t e = 0; e < end_in_back.size(); ++e)
      if (end_in_back[e] >= 0)
        worst = std::max(
            worst, static_cast<double>(
                       length(ends[e] - back_ends[static_cast<std::size_t>(end_in_back[e])])));
  }
  return worst;
}

}  // namespace fg::test
