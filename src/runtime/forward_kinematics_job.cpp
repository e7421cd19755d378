#include "fatgraph/runtime/forward_kinematics_job.h"

#include "quat_ops.h"

namespace fg::rt {

Status ForwardKinematicsJob::validate() const {
  if (!asset) return Error{"", 0, "ForwardKinematicsJob: no asset", ErrorCode::kInvalidArgument};
  const auto joints = static_cast<std::size_t>(asset->joint_count());
  if (rotations.size() != joints || out.size() != joints)
    return Error{"", 0,
                 "ForwardKinematicsJob: rotations and output must hold every joint (" +
                     std::to_string(joints) + ")",
                 ErrorCode::kInvalidArgument};
  if (!is_finite(root_position))
    return Error{"", 0, "ForwardKinematicsJob: the root position must be finite",
                 ErrorCode::kInvalidArgument};
  return Ok{};
}

Status ForwardKinematicsJob::run() const {
  if (Status s = validate(); !s) return s;
  // The root's translation is its world position; every other joint sits at
  // its rest offset.
  const Skeleton& s = asset->skeleton();
  out[0] = {rotations[0], root_position};
  for (std::size_t j = 1; j < rotations.size(); ++j)
    out[j] =
        detail::compose(out[static_cast<std::size_t>(s.parents[j])], rotations[j], s.offsets[j]);
  return Ok{};
}

}  // namespace fg::rt
