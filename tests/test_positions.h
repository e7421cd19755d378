// World positions of a frame, for the tests that compare two motions joint
// by joint (mapping, mirroring, root bones).
#pragma once

#include <vector>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/core/motion.h"

namespace fg::test {

// Every joint's world position in frame `f` (forward kinematics).
inline std::vector<Vec3> frame_positions(const Motion& m, int f) {
  std::vector<Transform> g(static_cast<std::size_t>(m.joint_count()));
  forward_kinematics(m, f, g);
  std::vector<Vec3> p;
  p.reserve(g.size());
  for (const Transform& t : g) p.push_back(t.translation);
  return p;
}

}  // namespace fg::test
