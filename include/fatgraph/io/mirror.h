// Left/right mirroring of motion: a left turn becomes a right turn by the
// same angle, a right-footed kick a left-footed one (issue 19). A corpus
// and its mirror image hold twice the motion, and a fat edge built from
// turns one way gains the other half of its parameter space.
//
// The mirror plane is x = 0: vertical (it holds +Y, the up axis after
// import), with normal +X. Any vertical plane gives the same motion up to a
// turn about +Y and a move on the floor, which the graph does not see; this
// one changes the sign of x and nothing else, so it is exact.
//
// Partners. A joint's mirror partner is found by name first: "Left" and
// "Right" anywhere in the name (also "left"/"right", "LEFT"/"RIGHT"), a
// first letter L/R or l/r ("LHipJoint", "lfemur", "l_hip"), or a last letter
// L/R or l/r after '_' or '.' ("hip_L", "hand.r"), each only where the
// partner's name exists. A joint named for one side without a partner of
// that name (exporters name one shoulder "LeftShoulder1" and the other
// "RightShoulder") takes the other side's unpaired joint under the
// partner of its parent with a bone of the same length. Every other joint
// lies on the plane (the spine, the head) and is its own partner.
//
// Rigs with other rest poses. The mirror does not need the rest pose to be
// symmetric: SNU's files, whose bones point along their own local X, mirror
// like CMU's T-pose. With R the reflection through the plane, joint j gets
// the world rotation R W_p R B_j (W_p its partner's, R W R a proper
// rotation: the axis reflected and negated) and the world position R P_p.
// B_j is fixed per joint: the rotation taking j's child offsets (and end
// sites) onto the reflections of its partner's, so that every bone lands on
// the reflection of its partner bone. On a rig where the identity or a half
// turn about an axis does that for every joint to kMirrorExactTolerance
// (symmetric at rest), B_j is that turn. Local
// rotations follow as B_parent^-1 (R q_p R) B_j, computed on the local
// rotations directly. Bones keep their own rest offsets (the mirrored
// motion plays on the same skeleton), so partner bones must be as long as
// each other.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/core/skeleton.h"
#include "fatgraph/core/vec3.h"
#include "fatgraph/io/joint_map.h"

namespace fg {

// Largest difference, as a fraction of skeleton_size() (the summed bone
// length, about 4 m on a human; so a few centimetres), between partner
// bones' lengths, or between a joint's child bone and the reflection of
// its partner's once turned by B_j. Captured skeletons agree to
// millimetres; a rig whose sides differ more is refused.
inline constexpr double kMirrorTolerance = 0.01;

// Largest miss, as a fraction of skeleton_size(), of a joint's child bones
// from their partners' reflections under an exact turn (the identity or a
// half turn about an axis) for the rig to take exact turns; one joint
// beyond it and every turn is fitted. CMU's rigs miss by at most 0.5%:
// their mirror copies each partner's local rotation
// with signs changed, as a mirrored pose is on a symmetric rig, and is its
// own inverse bit for bit. A fitted turn puts every bone on its partner's
// reflection, and mirroring twice then comes back to float rounding.
inline constexpr double kMirrorExactTolerance = 0.005;

struct MirrorPairs {
  // Per joint, its mirror partner (itself for a joint on the plane).
  std::vector<int> partner;
  // Per joint, B_j (see above): identity on a rig whose rest pose is
  // symmetric about a plane x = constant.
  std::vector<Quat> turn;
  // Per joint whose B_j is not the identity and has one bone below it (so
  // the bones fix B_j only up to a roll about that bone): the bone's
  // direction in the joint's frame, else zero. mirror_motion() takes the
  // roll, to the nearest quarter turn, that makes the mirrored joint's local
  // rotations nearest the original joint's (the rig's own convention for
  // that side).
  std::vector<Vec3> twist_axis;
  // The partners nearest the root that stand apart at rest (the hips):
  // the pair that says which side is which.
  int left_hip = -1, right_hip = -1;
  // Whether every turn is the identity or a half turn about an axis with
  // no roll left to fit: mirror_motion() then only changes signs and swaps
  // components, and mirroring twice gives the clip back bit for bit.
  bool exact = false;
  int pairs = 0;  // joints with another joint as partner, counted once per pair
};

// The partners of `skeleton` and their turns. Errors (naming `file` and the
// joints): no left/right pair below the root, partners whose parents are
// not partners, partner bones of other lengths, or a joint whose children
// are not the reflection of its partner's turned (beyond kMirrorTolerance).
[[nodiscard]] Result<MirrorPairs> find_mirror_pairs(const Skeleton& skeleton,
                                                    const std::string& file);

// The same, with each joint known by the name `names` gives it (a joint
// map, joint_map.h): a rig whose names say no side ("thigh_01", "J12") is
// paired through a map to names that do ("LeftUpLeg").
[[nodiscard]] Result<MirrorPairs> find_mirror_pairs(const Skeleton& skeleton,
                                                    const std::string& file, const JointMap& names);

// The mirror image of `motion` (same skeleton, frames and rate); `source`
// is the original's with "~m" appended. Precondition: `pairs` came from
// find_mirror_pairs(motion.skeleton, ...).
Motion mirror_motion(const Motion& motion, const MirrorPairs& pairs);

}  // namespace fg
