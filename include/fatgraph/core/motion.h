// A clip of motion: a skeleton and, for every frame, each joint's local
// rotation and local translation.
//
// Storage is frame-major: element (f, j) is at index f * joint_count + j.
// Translations hold the joint's position in its parent's frame (metres after
// import_motion(), the file's units straight from a reader):
// the rest offset for joints without position channels, the animated value
// for the root (and for any joint whose file animates its position).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/quat.h"
#include "fatgraph/core/skeleton.h"
#include "fatgraph/core/vec3.h"

namespace fg {

struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 30.0;  // seconds per frame, > 0
  int frame_count = 0;
  std::vector<Quat> rotations;     // frame_count * joint_count
  std::vector<Vec3> translations;  // frame_count * joint_count
  std::string source;              // file it was read from, for messages

  int joint_count() const { return skeleton.joint_count(); }
  double fps() const { return 1.0 / frame_time; }
  double duration() const { return frame_count * frame_time; }

  std::span<Quat> frame_rotations(int f) {
    return {rotations.data() + static_cast<size_t>(f) * joint_count(),
            static_cast<size_t>(joint_count())};
  }
  std::span<const Quat> frame_rotations(int f) const {
    return {rotations.data() + static_cast<size_t>(f) * joint_count(),
            static_cast<size_t>(joint_count())};
  }
  std::span<Vec3> frame_translations(int f) {
    return {translations.data() + static_cast<size_t>(f) * joint_count(),
            static_cast<size_t>(joint_count())};
  }
  std::span<const Vec3> frame_translations(int f) const {
    return {translations.data() + static_cast<size_t>(f) * joint_count(),
            static_cast<size_t>(joint_count())};
  }
  // Local translation of joint 0, the file's root. Root motion (the body's
  // path and facing) belongs to find_body_root() (body_root.h), which is
  // joint 0 unless the file puts a static root above the hips.
  Vec3 root_translation(int f) const {
    return translations[static_cast<size_t>(f) * joint_count()];
  }

  // Resizes the arrays for `frames` frames; new frames hold rest translations
  // and identity rotations.
  void resize(int frames);
};

// Checks sizes, a positive finite frame time, unit finite rotations and
// finite translations. The error names no file; the caller knows which it
// read.
Status validate_motion(const Motion& motion);

// Frames [first, end) of `motion` as a new clip. Precondition:
// 0 <= first <= end <= frame_count.
Motion slice_frames(const Motion& motion, int first, int end);

// Multiplies every offset and translation by `factor` (unit conversion),
// in double precision so that e.g. 10 cm becomes exactly the float 0.1 m.
void scale_motion(Motion& motion, double factor);

}  // namespace fg
