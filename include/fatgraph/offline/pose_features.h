// Pose features for the frame-to-frame distance of Kovar, Gleicher & Pighin
// (2002): every frame's global joint positions, weighted per joint, grouped
// into windows of W consecutive frames that never straddle two clips.
//
// A corpus is a list of clips laid end to end: global frame index f runs over
// clip 0's frames, then clip 1's, and so on. All clips must share one joint
// count (weights are per joint) and one frame rate (resample on import).
//
// Windows. Frame f's window is the W frames starting at
//   s(f) = clamp(f − h, first frame of f's clip, last frame of the clip − W + 1),
//   h = (W − 1) / 2 (integer division),
// i.e. centred on f (for even W it holds one frame more after f than before),
// and shifted inwards near the clip's ends so that every window is a full W
// frames of one clip. The first h and last W − 1 − h frames of a clip thus
// reuse the nearest full window and get identical rows in the matrix. A clip
// shorter than W frames is an error.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/core/vec3.h"

namespace fg {

// Longest window the distance engine supports (frames): 1/3 s at up to
// 1,536 fps. Longer windows are refused by PoseFeatures::build.
inline constexpr int kMaxWindowFrames = 512;
// Heights a character may be given (metres): from a 1 mm model to a 1 km
// giant, so that a unit mistake (centimetres read as metres) is still
// accepted but a 0 or a NaN is not.
inline constexpr double kMinCharacterHeight = 1e-3;
inline constexpr double kMaxCharacterHeight = 1e3;

struct PoseFeatureOptions {
  // Frames per window; unset: round(fps / 3), at least 1 (10 at 30 fps).
  // [Units] frames at the clips' rate. [Limit] 1..kMaxWindowFrames.
  std::optional<int> window;
  // One weight per joint, or empty for default_joint_weights(clips).
  // [Limit] finite, >= 0, not all 0.
  std::vector<double> joint_weights;
  // Character height that distances are divided by; unset: measured (the
  // median over the clips of measure_height(), see body_scale.h).
  // [Units] metres. [Limit] kMinCharacterHeight..kMaxCharacterHeight.
  std::optional<double> height;
  // Label every frame's foot contacts (the legs find_legs() finds from the
  // clips' mean joint heights, each clip labelled by label_contacts(); see
  // offline/foot_contacts.h), for GraphBuildOptions::match_contacts.
  bool contacts = false;
};

// Uniform weights over the joints, except that a joint whose rest offset is
// shorter than 1 mm and whose position is not animated (it sits exactly on
// its parent, like CMU's LHipJoint or LeftShoulder) gets 0, so that such
// duplicates do not count twice. Uniform weights serve locomotion and kicks
// alike: the feet and hands carry as much weight as the spine.
std::vector<double> default_joint_weights(const Skeleton& skeleton);

// The weights PoseFeatures::build uses when none are given: those of the
// first clip's skeleton (above), and 0 for every joint fixed in the world in
// every clip (joints_fixed_in_world(), body_root.h), such as a static root
// above the hips: a point that never moves is no part of the pose, yet the
// window alignment would move it and so make it count. Precondition: clips
// is non-empty and every clip has the first clip's joint count.
std::vector<double> default_joint_weights(std::span<const Motion* const> clips);

// The features of a corpus, immutable once built. Memory: about
// 24 bytes × joints + 72 bytes per frame (positions kept for the reference).
class PoseFeatures {
 public:
  // Builds features for `clips` (metres, Y up, as from import_motion()).
  // Errors: no clips, a clip without frames or shorter than the window,
  // differing joint counts or frame rates, bad weights, all weights zero.
  static Result<PoseFeatures> build(std::span<const Motion* const> clips,
                                    const PoseFeatureOptions& options = {});

  int frame_count() const { return frames_; }
  int clip_count() const { return static_cast<int>(clip_first_.size()) - 1; }
  int window() const { return window_; }
  double height() const { return height_; }          // metres
  double frame_time() const { return frame_time_; }  // seconds
  int joint_count() const { return joints_; }
  int used_joint_count() const { return static_cast<int>(used_.size()); }  // joints with weight > 0
  const std::vector<double>& joint_weights() const { return weights_; }
  // First global frame of clip c (c in [0, clip_count()]; clip_count() gives
  // frame_count()).
  int clip_first(int c) const { return clip_first_[static_cast<std::size_t>(c)]; }
  // Clip holding global frame f. Precondition: 0 <= f < frame_count().
  int clip_of(int f) const;
  // First frame of frame f's window (see the top of this file).
  int window_start(int f) const;
  // Legs labelled (0 unless built with PoseFeatureOptions::contacts and
  // the skeleton has legs), and whether leg `leg` is planted at global frame
  // f. Precondition: 0 <= f < frame_count(), 0 <= leg < contact_legs().
  int contact_legs() const { return contact_legs_; }
  bool planted(int f, int leg) const {
    return contacts_[static_cast<std::size_t>(f) * static_cast<std::size_t>(contact_legs_) +
                     static_cast<std::size_t>(leg)] != 0;
  }
  // Global position (metres) of joint j at global frame f.
  Vec3 position(int f, int j) const {
    return positions_[static_cast<std::size_t>(f) * static_cast<std::size_t>(joints_) +
                      static_cast<std::size_t>(j)];
  }

  // Internals used by the distance engine (distance_matrix.cpp). Per frame,
  // for the K = used_joint_count() weighted joints, √w times the joint
  // position minus the frame's weighted centroid, in float:
  //   uvt: frames × 3K, [x (K) | z (K) | y (K)]
  // and in double the centroid (cx, cy, cz; x and z relative to the corpus
  // mean, which changes no distance) and a = Σ w|p − c|² (from the float
  // values, so that the GEMM's diagonal matches it). Per window start s (0
  // where s starts no full window): the mean centroid (mx, mz) over the
  // window and self = Σ_k a + Σ w · Σ_k |(cx, cz) − (mx, mz)|². Per frame
  // h = √(Σ w) (cy − mean cy) in float, per window start self_e = self + Σ_k h².
  struct Frames {
    std::vector<float> uvt, h;
    std::vector<double> cx, cy, cz, a;
    std::vector<double> mx, mz, self, self_e;
    double weight_sum = 0.0;  // Σ w over joints
  };
  const Frames& frames() const { return f_; }

 private:
  int frames_ = 0;
  int window_ = 1;
  int joints_ = 0;
  double height_ = 1.0;
  double frame_time_ = 1.0 / 30.0;
  std::vector<int> clip_first_;
  std::vector<int> clip_of_;
  int contact_legs_ = 0;
  std::vector<std::uint8_t> contacts_;  // frame-major, contact_legs_ per frame
  std::vector<int> used_;
  std::vector<double> weights_;
  std::vector<Vec3> positions_;
  Frames f_;
};

}  // namespace fg
