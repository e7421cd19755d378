// A character playing a compiled fat graph (Shin & Oh section 5): it walks
// the graph one fat edge at a time, blends the edge's members with the
// caller's weights under time warping, accumulates root motion, and hides
// the pose mismatch at hubs by inertialization.
//
// Life cycle: create() sizes every buffer once; after that, update(),
// set_weights(), queue_action() and the accessors allocate nothing (a test
// counts allocations). A character holds a pointer to its asset, which must
// outlive it and is never modified, so any number of characters (on any
// threads) share one asset.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/transform.h"
#include "fatgraph/runtime/asset.h"

namespace fg::rt {

struct CharacterOptions {
  // Hub to start at; its default continuation plays first.
  int start_hub = 0;
  // Half-life (seconds) of the decaying offset that removes the pose and
  // root-height mismatch at a hub (a critically damped spring towards 0,
  // Holden's formulation of Bollo's inertialization). 0.035 s leaves 0.3% of
  // the mismatch after 0.2 s; docs/runtime.md has the measured trade-off
  // (shorter: higher accelerations; longer: the offset slides planted feet).
  // 0 turns inertialization off (the mismatch then shows as a pop).
  float inertialization_halflife = 0.035f;
  // Power-iteration steps per joint and frame (see blend.h); the first frame
  // of a character takes 4 whatever this says.
  int blend_iterations = 1;
  // World placement of the start: floor position (y ignored) and heading
  // (radians about +Y; 0 faces +Z).
  Vec3 start_position{};
  float start_heading = 0.0f;
};

// Longest time one update() may advance (seconds); longer steps are clamped
// so a hitch of the caller cannot make one call walk thousands of edges.
inline constexpr float kMaxUpdateSeconds = 1.0f;

class Character {
 public:
  // Errors: a start hub out of range, halflife negative or not finite,
  // iterations outside 1..8. The asset must satisfy validate_asset().
  [[nodiscard]] static Result<Character> create(const Asset& asset,
                                                const CharacterOptions& options = {});

  // Weights over fat edge `fat_edge`'s members (in the asset's member order),
  // kept for that edge until changed; they take effect at once when the edge
  // is playing. They are normalised to sum 1; only non-zero ones cost time.
  // Errors: an edge out of range, a wrong count, a negative or non-finite
  // weight, all zero. Default: all weight on the edge's reference member.
  [[nodiscard]] Status set_weights(int fat_edge, std::span<const float> weights);

  // The same, but kept aside until `fat_edge` next starts at a hub (also
  // when it is playing now and loops back to itself): a new mix without a
  // change in mid-segment. Same errors.
  [[nodiscard]] Status set_weights_at_next_start(int fat_edge, std::span<const float> weights);

  // Plays `fat_edge` next, from the first hub it leaves that the character
  // reaches (normally the end of the current edge). A newer request replaces
  // an older one. -1 clears it. Error: out of range.
  [[nodiscard]] Status queue_action(int fat_edge);
  int queued_action() const { return queued_; }

  // The fat edge played at `hub` when nothing is queued (default: the
  // hub's largest outgoing edge). Error: the edge does not leave the hub.
  [[nodiscard]] Status set_default_action(int hub, int fat_edge);

  // Advances by dt seconds (clamped to [0, kMaxUpdateSeconds]).
  void update(float dt);

  // State after the last update.
  int fat_edge() const { return edge_; }
  int hub() const;                                 // the hub the current edge leaves
  float reference_frame() const { return time_; }  // on the current edge's reference
  double time() const { return clock_; }           // seconds since create()
  double edge_start_time() const { return edge_start_clock_; }
  std::uint64_t edges_started() const { return edges_started_; }  // counts the first edge
  int active_members() const { return static_cast<int>(active_.size()); }
  Transform root() const { return {rotations_[0], root_position_}; }
  float heading() const { return heading_; }
  // Local rotations of every joint; element 0 is the root's world rotation.
  std::span<const Quat> local_rotations() const { return rotations_; }
  const Asset& asset() const { return *asset_; }

  // Copies the pose into caller-owned buffers: joint_count rotations (root's
  // in world space, the others local) and the root's world position.
  void pose(std::span<Quat> rotations, Vec3& root_position) const;

  // World transforms of every joint by forward kinematics, into the
  // character's own buffer (returned), or into `out` (joint_count).
  std::span<const Transform> forward_kinematics();
  void forward_kinematics(std::span<Transform> out) const;

 private:
  Character() = default;
  struct Sample;  // a member's frame pair for one evaluation
  void start_edge(int fat_edge, bool transition);
  void rebuild_active();
  // Checks the weights (set_weights' errors) and writes them normalised into
  // `into` (laid out like Asset::members) over the edge's range.
  Status store_weights(int fat_edge, std::span<const float> weights,
                       std::vector<float>& into) const;
  float reference_rate() const;      // reference frames per output frame, at time_
  float rate_on_piece(int r) const;  // the same on reference piece [r, r + 1]
  void advance_root(float t0, float t1);
  // The blend of the current edge at reference frame t; `start` (may alias
  // `out`) seeds the power iteration.
  // Buffers are structures of arrays like one frame of Asset::rotations.
  void blend_pose(float t, const float* start, float* out, float& height, int iterations);
  void transition();
  void decay_offsets(float dt);
  int next_edge() const;

  const Asset* asset_ = nullptr;
  CharacterOptions options_;
  int joints_ = 0;
  // Per fat edge weights, laid out like Asset::members.
  std::vector<float> weights_;
  std::vector<float> pending_weights_;        // like weights_
  std::vector<char> pending_;                 // per fat edge: pending_weights_ set
  std::vector<std::int32_t> default_action_;  // per hub
  int queued_ = -1;

  int edge_ = 0;
  float time_ = 0.0f;  // reference frame
  int ref_last_ = 1;   // reference frame count - 1
  // Non-zero weights of the current edge: member index (asset-wide) and weight.
  std::vector<std::int32_t> active_;
  std::vector<float> active_weight_;

  Vec3 root_position_{};
  float heading_ = 0.0f;
  float height_ = 0.0f;
  std::size_t stride_ = 0;  // Asset::joint_stride()
  std::vector<float> raw_;  // last blend without offsets (structure of arrays)
  std::vector<float> accumulator_;
  std::vector<float> scratch_a_, scratch_b_, scratch_c_;
  std::vector<Quat> rotations_;  // output (root = world)
  // Per active member, the evaluation in progress: first frame (asset-wide)
  // and the fraction towards the next.
  std::vector<std::int32_t> sample_frame_;
  std::vector<float> sample_fraction_;
  bool first_frame_ = true;
  // Inertialization: per joint rotation-vector offset and its velocity
  // (structures of arrays: x, y, z components, stride_ each), and the root
  // height's; offsets are applied as exp(offset) * blend.
  std::vector<float> offset_, offset_velocity_;
  std::vector<float> shown_;  // exp(offset) * blend, structure of arrays
  float height_offset_ = 0.0f, height_offset_velocity_ = 0.0f;
  float offset_time_left_ = 0.0f;

  std::vector<Transform> globals_;

  double clock_ = 0.0, edge_start_clock_ = 0.0;
  std::uint64_t edges_started_ = 0;
};

}  // namespace fg::rt
