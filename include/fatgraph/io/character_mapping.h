// Several performers, one character: clips of the same skeleton topology
// and other proportions mapped onto one character skeleton, for the pose
// metric and for playing.
//
// The mapping turns each character bone in the world from its rest pose as
// the clip's bone turns from the clip's rest pose (Skeleton::rest_rotations),
// so that rigs whose bones have other local axes (a glTF or FBX rig with
// bone-aligned axes under a BVH capture) take the same motion; where both
// rest poses are the zero-rotation pose (BVH onto BVH) this is each joint's
// local rotation copied as recorded. It scales the
// root's translation by the ratio of leg lengths (hip to ankle, character
// over clip), so that a shorter performer's strides and hip height become
// the character's. Joints are matched by name below each skeleton's body
// root (body_root.h), so a file with a static root above the hips matches
// one without it. A character joint the clip lacks takes its rest rotation;
// a clip joint the character
// lacks is dropped, and its rotation passes to the joints below it so that
// they keep their world orientation. The main chain (body root, spine to
// the head, both legs to the ankles) must be there: a clip without part of
// it is refused.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/joint_map.h"
#include "fatgraph/core/motion.h"

namespace fg {

// The clip with its body root as the skeleton's root: the static joints
// above it are dropped and the body root's world transform becomes the
// root's rotation and translation in every frame. `body` is
// find_body_root(motion); 0 returns the clip as it is.
Motion from_body_root(const Motion& motion, int body);

// The character skeleton a clip gives: its skeleton from its body root down.
Skeleton character_skeleton(const Motion& clip);

// A character skeleton from a file: a BVH or a scene file (FBX, glTF,
// Collada, with its rig's rest pose; its motion finds the body root and,
// unless options.scale, the unit), or an ASF alone (its own unit
// unless options.scale). Rates and the up axis in `options` do not matter.
Result<Skeleton> import_character_skeleton(const std::string& path, const ImportOptions& options);

// The two ankles: joints whose name holds "foot" or "ankle" (any case)
// while their parent's does not, when there are exactly two of them that
// hang at least two joints below the root; else empty (no legs known).
std::vector<int> find_ankles(const Skeleton& skeleton);

// The main chain of a character skeleton, in joint order: the root, every
// joint from the root to the head (find_head_joint, body_scale.h) and from
// the root to each ankle.
std::vector<int> main_chain_joints(const Skeleton& character);

// Summed length of both legs, hip to ankle (the two bones above each
// ankle), in the skeleton's units; 0 when find_ankles finds no legs.
double leg_length(const Skeleton& skeleton);

// What mapping a clip onto the character changed.
struct MappingReport {
  double root_scale = 1.0;  // character leg length / the clip's
  // Character joints the clip lacks (they keep the rest rotation), and clip
  // joints the character lacks (dropped), by name.
  std::vector<std::string> missing;
  std::vector<std::string> dropped;
  // The clip was on the character skeleton already: nothing changed.
  bool identical = false;
};

struct CharacterMapping {
  Motion motion;  // on the character skeleton
  MappingReport report;
};

// Maps `clip` onto `character` (joint names renamed by `names` first).
// Errors (naming the clip): a main-chain joint of the character the clip
// lacks (the first one), a joint that hangs from another parent than in
// the character (another topology), two clip joints with one name after
// renaming, a body root of another name.
Result<CharacterMapping> map_onto_character(Motion clip, const Skeleton& character,
                                            const JointMap& names = {});

// Maps every clip in place (as map_onto_character); one report per clip.
// Errors name the clip.
Result<std::vector<MappingReport>> map_clips_onto_character(std::vector<Motion>& clips,
                                                            const Skeleton& character,
                                                            const JointMap& names = {});

// Checks that every character name of the map is a joint of `character`
// (a misspelt name would silently match nothing). Errors name the map's
// file and line.
Status check_joint_map_targets(const JointMap& names, const Skeleton& character);

// Whether `motion` is on `skeleton`: same names, parents, offsets, end
// sites and rest rotations. A character skeleton has no static root above its body, so a clip
// on it needs no mapping.
bool is_on_skeleton(const Motion& motion, const Skeleton& skeleton);

}  // namespace fg
