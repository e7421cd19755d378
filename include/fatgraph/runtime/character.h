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

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/transform.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/blend.h"

namespace fg::rt {

// How a blend's reference time advances (see Character::update).
enum class BlendTiming : std::uint8_t {
  // Each output frame advances the reference by 1 / Σ wᵢ sᵢ, sᵢ = dFᵢ/dT
  // the members' frames per reference frame: the blend's frames per
  // reference frame are the weighted mean of its members', so its duration
  // is the weighted mean of theirs and its root speed lies between theirs
  // (registration-curve timing, Kovar & Gleicher 2003). The default.
  kMemberDurations,
  // Shin & Oh's Eq. (2) as printed: ΔT = Σ wᵢ (dT/dFᵢ) Δt, the weighted
  // mean of the inverse slopes. Its duration is the weighted harmonic mean
  // of the members' on each piece, shorter than every member's where their
  // slopes differ (kept for comparison: docs/runtime.md has the figures).
  kPaperEq2,
};

struct CharacterOptions {
  // Hub to start at; its default continuation plays first.
  // [Limit] 0..hubs - 1.
  int start_hub = 0;
  // Fat edge to play first instead (start_hub is then the hub it leaves), or
  // -1 for start_hub's default. [Limit] -1..fat edges - 1.
  int start_edge = -1;
  // Half-life (seconds) of the decaying offset that removes the pose and
  // root-height mismatch at a hub (a critically damped spring towards 0,
  // Holden's formulation of Bollo's inertialization). 0.07 s keeps every
  // corpus's largest rotation step within its takes' (0.035 s left pops on
  // CMU 69 and the sneaking); the slide a long offset gives planted feet is
  // what foot locking removes. docs/runtime.md and docs/quality.md have the
  // measured trade-off. 0 turns inertialization off (the mismatch then
  // shows as a pop). [Units] seconds. [Limit] >= 0, finite.
  float inertialization_halflife = 0.07f;
  // How hard a hub's offset may start to move a joint, in multiples of the
  // asset's own Asset::angular_acceleration_p99(). A joint whose offset and
  // velocity mismatch would start the spring faster (y² |x| + 2 y |v|)
  // decays on a longer half-life instead, up to 4 times
  // inertialization_halflife in steps of √2; the root and the legs share
  // the longest of theirs, as does the anchor's move (so a planted foot
  // stays put). Large mismatches then ease out like the members move,
  // small ones still go in 0.07 s: the sneaking's hub acceleration fell
  // from 1.84 to 0.93 times its takes' p99, the HDM05 kicks' from 1.06 to
  // 0.65, and no other corpus moved (docs/quality.md, "Half-lives that fit
  // the offset"). 0 = every joint on inertialization_halflife.
  // [Limit] >= 0, finite.
  float inertialization_acceleration = 1.5f;
  // Whether a hub's decaying offsets may add to a joint's turn in a frame
  // only so much that it stays within the fastest the members ever turn
  // (Asset::rotation_step_max()); what is held back decays later. The
  // HDM05 kicks' wrist, 4 frames after a hub, turned 0.97 rad in a frame
  // where its member turns 0.91 and the takes at most 0.96
  // (docs/quality.md, "Offsets within the members' fastest turn").
  bool offset_steps_within_members = true;
  // Power-iteration steps per joint and frame (see blend.h); the first frame
  // of a character takes 4 whatever this says. [Limit] 1..kMaxBlendIterations.
  int blend_iterations = 1;
  // Half-life (seconds) of the springs that carry the blend weights towards
  // a new set_control() value's while an edge plays, so a stick flicked
  // from long to short steps changes the blend over a few frames, not in
  // one (a pop). At an edge's start the control applies at once. 0 = at
  // once always. [Units] seconds. [Limit] >= 0, finite.
  float control_halflife = 0.08f;
  // Most negative weight set_weights() accepts (0 = none: convex blends
  // only). Negative weights extrapolate beyond the members (a parameter
  // space built with extrapolation stores some; its grid applies them
  // whatever this says). The blended frames per reference frame are kept at
  // or above half the shortest member's so that such a blend always moves
  // on, at most twice as fast as its fastest member. [Limit] 0..1.
  float max_negative_weight = 0.0f;
  BlendTiming timing = BlendTiming::kMemberDurations;
  // Foot locking (docs/foot_locking.md). A leg whose blended contact label
  // (its members' Asset::contacts, weighted) reaches 1/2 is planted: its
  // contact joint stays where it touched down, held there by two-bone IK on
  // the hip and knee with the foot's blended orientation kept. It lets go
  // when the label drops below 1/2, or when the blend's own foot has moved
  // foot_unlock_distance (times the asset's height) away from the lock (it
  // may plant again once back within half that distance of the blend's
  // foot), and a critically damped offset of half-life
  // foot_release_halflife (seconds) returns the foot to the blend.
  // A foot the blend moves along the floor faster than a touch-down glide
  // can absorb (3% of the height times the plant spring's rate,
  // 2 ln 2 / foot_plant_halflife: 1.8 m/s on a 1.7 m body) is not planted,
  // or is let go as at a lift-off, whatever its label: after a hub between
  // unlike poses the inertialized pose carries such a foot, and holding it
  // bends the knee against the blend.
  // A touch-down glides to a stop on a spring of half-life
  // foot_plant_halflife, so neither end jumps in position or velocity.
  // docs/foot_locking.md has the measured trade-off (a quicker release
  // steps the knee faster than the takes do; a slower glide slides). Off: the blend's feet as
  // they are (skating where members disagree). Assets without legs play
  // without it whatever this says.
  bool foot_locking = true;
  float foot_release_halflife = 0.12f;  // [Units] seconds. [Limit] > 0, finite.
  float foot_plant_halflife = 0.04f;    // [Units] seconds. [Limit] > 0, finite.
  float foot_unlock_distance = 0.1f;    // [Units] asset heights. [Limit] > 0, finite.
  // How fast the IK may turn a knee away from the blend's angle, or back to
  // it: its turn of the knee changes by at most this much per second, so
  // that a lock let go while the blend already bends the knee fast does not
  // add its spring's turn to the blend's (a knee pop); and the shown knee
  // turns no faster in a frame than the blend's own or this rate. Where
  // the limits bind, the foot falls short of the lock for those frames.
  // docs/foot_locking.md has the sweep. [Units] radians per second.
  // [Limit] > 0, finite.
  float foot_knee_rate = 0.75f;
  // The feet anchored at hubs. At a hub the inertialization offset keeps
  // the pose the old blend showed and decays towards the new blend's, so a
  // foot planted in both moves, relative to the root, by the difference
  // between the two poses' feet: with the root following the blend alone,
  // that foot slides over the offset's life (the largest part of the
  // skating foot locking has to remove). Anchored, the root instead moves
  // along the floor by that difference (the feet planted in both blends,
  // weighted by the lesser of their blended contact labels at the hub), on
  // the offsets' own spring, so that the planted foot stays where it stood
  // while the pose converges.
  // The character then lands that difference away from where the blend's
  // own displacement alone would put it; targets, predicted_edge_end() and
  // the reports' `expected` include it. Assets without legs, and a
  // half-life of 0, play without it. docs/quality.md has the measures.
  bool anchor_feet_at_hubs = true;
  // World placement of the start: floor position (y ignored) and heading
  // (radians about +Y; 0 faces +Z). [Units] metres, radians. [Limit] finite.
  Vec3 start_position{};
  float start_heading = 0.0f;
};

// What a target (Character::set_target) resolved to.
struct TargetReport {
  int fat_edge = -1;         // the edge aimed (-1: none yet)
  bool resolved = false;     // false: a prediction, made before the edge started
  float u = 0.0f, v = 0.0f;  // the control it maps to, in [-1, 1]^2
  float outside =
      0.0f;  // metres from the target's plane point to the expected landing's (0: reached)
  float off_plane = 0.0f;  // metres from the target to the edge's plane (signed)
  Vec3 target{};           // world
  Vec3 expected{};         // world position the joint is expected to reach
  // World heading (radians about +Y) the root is expected to have at the
  // edge's end on a locomotion space; the start heading on any other.
  float expected_heading = 0.0f;
  // Character::edges_started() of the edge it was resolved for.
  std::uint64_t edge_serial = 0;
};

// The root's motion over one Character::update(), for an engine that moves
// its own transform (a physics capsule) with the character.
struct RootMotion {
  // Floor displacement (metres; y is always 0) in the character's frame at
  // the start of the update: +Z is where it faced then, +X its left.
  Vec3 translation{};
  // Heading change (radians about +Y, counter-clockwise seen from above).
  float yaw = 0.0f;
};

// What happened during an update (Character::events()).
enum class EventType : std::uint8_t {
  // A hub was reached: `hub`, at the end of `fat_edge` (the edge that ended).
  kHubReached,
  // The edge queued by queue_action() started: `fat_edge` from `hub`.
  kActionStarted,
  // `fat_edge` started from `hub` (also the first edge, at create()); its
  // non-zero weights are `members` / `weights`.
  kEdgeStarted,
  // A target (set_target) was resolved for `fat_edge` as it started: the
  // control (u, v) it maps to, the expected landing and how far that lies
  // from the target (`outside`, metres; 0: reached).
  kTargetResolved,
  // The stick control (set_control) applied to `fat_edge` as it started was
  // clamped: outside [-1, 1]^2, or where the edge cannot reach (outside its
  // reachable region; `outside` is then the plane distance to the samples'
  // hull, metres, 0 when inside it). (u, v) is the control applied.
  kControlClamped,
};

// At most this many member weights are carried by one kEdgeStarted event.
inline constexpr int kEventMembers = 8;

struct Event {
  EventType type = EventType::kEdgeStarted;
  // Seconds after the start of the update() that raised it, in [0, dt]:
  // where in the frame it happened.
  float time = 0.0f;
  int fat_edge = -1;
  int hub = -1;
  // Character::edges_started() of the edge concerned (kHubReached: of the
  // edge that ended).
  std::uint64_t edge_serial = 0;
  // kEdgeStarted: how many members have a non-zero weight, and the heaviest
  // kEventMembers of them (asset-wide member index, weight), heaviest first.
  int member_count = 0;
  std::array<std::int32_t, kEventMembers> members{};
  std::array<float, kEventMembers> weights{};
  // kTargetResolved and kControlClamped.
  float u = 0.0f, v = 0.0f;
  float outside = 0.0f;
  Vec3 expected{};  // kTargetResolved: world position the joint should reach
};

// Events kept per update; later ones are dropped (and counted).
inline constexpr int kEventCapacity = 16;

// Longest time one update() may advance (seconds); longer steps are clamped
// so a hitch of the caller cannot make one call walk thousands of edges.
inline constexpr float kMaxUpdateSeconds = 1.0f;

class Character {
 public:
  // Errors: a start hub out of range, halflife negative or not finite,
  // iterations outside 1..8, max_negative_weight outside [0, 1], a foot
  // half-life or unlock distance not positive and finite, an unchecked
  // (default-constructed) asset.
  [[nodiscard]] static Result<Character> create(const Asset& asset,
                                                const CharacterOptions& options = {});

  // Weights over fat edge `fat_edge`'s members (in the asset's member order),
  // kept for that edge until changed; they take effect at once when the edge
  // is playing. They are normalised to sum 1; only non-zero ones cost time.
  // Errors: an edge out of range, a wrong count, a non-finite weight or one
  // below -max_negative_weight, a sum that is not positive. Default: all weight on the edge's
  // reference member.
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

  // 2D control (parameter_space.h): (u, v) in [-1, 1]^2 (clamped) over the
  // parameter space of the edge playing (followed by a spring, see
  // CharacterOptions::control_halflife) and of every edge that starts later
  // (at once), until clear_control(). Edges without a parameter space
  // keep their weights. Constant time, no allocation. Error: not finite.
  [[nodiscard]] Status set_control(float u, float v);
  void clear_control() { control_on_ = false; }
  bool has_control() const { return control_on_; }

  // Aims an edge's joint of interest at a world point (metres): the point is
  // taken into the edge's start frame and onto its plane, and the grid gives
  // the weights (parameter_space.h's aim(): outside the reachable region,
  // those of the reachable grid point that lands nearest).
  // `now`: the edge playing, in the frame where it started (best called when
  // it has just started: the motion already played used the old weights).
  // Otherwise the next edge that starts, resolved exactly in its own start
  // frame when it starts; the report returned is then a prediction from
  // where the current edge is expected to end (target_report() has the
  // resolved one afterwards). A newer target replaces a pending one. Errors:
  // a point not finite; `now` on an edge without a parameter space. A
  // pending target waits for the next edge that has a parameter space.
  [[nodiscard]] Result<TargetReport> set_target(Vec3 world_point, bool now = false);
  // The same, knowing the target that will follow it (`then_point`, world
  // metres): on a locomotion space (the root at the edge's end) the landing
  // may then trade distance from `world_point` for a heading from which the
  // next edge reaches `then_point` (the squared distance from the target
  // plus the squared distance by which `then_point` falls outside the next
  // edge's sample hull, least over the grid's reachable points). A path
  // given point by point is followed without the heading drifting off.
  // Costs O(grid^2) more per target. Errors as set_target's, and a
  // `then_point` not finite.
  [[nodiscard]] Result<TargetReport> set_target(Vec3 world_point, Vec3 then_point,
                                                bool now = false);
  bool has_pending_target() const { return target_pending_; }
  const TargetReport& target_report() const { return target_report_; }

  // Advances by dt seconds (clamped to [0, kMaxUpdateSeconds]).
  void update(float dt);

  // The root's motion over the last update() (zero before the first and
  // for dt = 0). Applied to an engine transform that started where the
  // character did, the sum over updates is the character's own floor
  // position and heading (to float rounding), whatever set_root() did.
  const RootMotion& root_motion() const { return root_motion_; }

  // What happened during the last update(), in order (the first update's
  // list begins with create()'s kEdgeStarted, at time 0). A fixed-capacity
  // queue, refilled by each update: read it before the next. No allocation.
  std::span<const Event> events() const {
    return {events_.data(), static_cast<std::size_t>(event_count_)};
  }
  // Events the last update() raised beyond kEventCapacity (not kept).
  int events_dropped() const { return events_dropped_; }

  // Places the character at a floor position (y ignored) and heading
  // (radians about +Y; 0 faces +Z), now: a teleport, or an engine's
  // correction after its capsule met a wall. The pose, the edge, its time
  // and weights are unchanged, so the body does not pop; what the character
  // holds in the world moves with it (planted feet, the current edge's
  // start frame and its expected target landing). A pending target keeps
  // its world point. Errors: a position or heading that is not finite.
  [[nodiscard]] Status set_root(Vec3 floor_position, float heading);

  // State after the last update.
  int fat_edge() const { return edge_; }
  int hub() const;                                 // the hub the current edge leaves
  float reference_frame() const { return time_; }  // on the current edge's reference
  double time() const { return clock_; }           // seconds since create()
  double edge_start_time() const { return edge_start_clock_; }
  std::uint64_t edges_started() const { return edges_started_; }  // counts the first edge
  // Eq. (2)'s dT/dt now: reference frames per second at the current time.
  float reference_speed() const;
  // The frame the current edge started in: floor position (y = 0) and
  // heading (radians about +Y) of the root then.
  Vec3 edge_start_position() const { return edge_start_position_; }
  float edge_start_heading() const { return edge_start_heading_; }
  // Where the current edge is expected to end with the current weights: the
  // root's floor position (y = 0) and heading.
  void predicted_edge_end(Vec3& position, float& heading) const;
  int active_members() const { return static_cast<int>(active_.size()); }
  // The current edge's members with non-zero weight (asset-wide member
  // indices) and their weights, in the edge's member order.
  std::span<const std::int32_t> active_member_indices() const { return active_; }
  std::span<const float> active_member_weights() const { return active_weight_; }
  Transform root() const { return {rotations_[0], root_position_}; }
  float heading() const { return heading_; }
  // Local rotations of every joint; element 0 is the root's world rotation.
  std::span<const Quat> local_rotations() const { return rotations_; }
  const Asset& asset() const { return *asset_; }

  // Switches foot locking (CharacterOptions::foot_locking) on or off from
  // the next update. Off, planted feet are released as at a lift-off and
  // spring back to the blend; on, legs start planting at their next
  // touch-down. No allocation.
  void set_foot_locking(bool on);
  bool foot_locking() const { return options_.foot_locking; }

  // Foot locking's state per leg (Asset::legs order) after the last update:
  // whether the leg is planted and where its contact joint comes to rest
  // (world; a touch-down glides there within a few half-lives), and the
  // blended contact label in [0, 1]. All false and 0 with locking off.
  bool foot_planted(int leg) const { return feet_[static_cast<std::size_t>(leg)].planted; }
  Vec3 foot_lock_position(int leg) const { return feet_[static_cast<std::size_t>(leg)].lock; }
  float foot_contact(int leg) const { return feet_[static_cast<std::size_t>(leg)].contact; }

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
  // What start_edge() decided, for the events announce_edge() raises.
  struct EdgeStart {
    bool resolved = false, clamped = false;
    float clamped_by = 0.0f;
  };
  EdgeStart start_edge(int fat_edge, bool transition);
  void announce_edge(const EdgeStart& start);
  // The hub's shown pose is in hub_shown_ and its velocity in hub_velocity_;
  // these are the rest, for settle_hub().
  struct HubState {
    float step_s = 0.0f;  // half a frame (seconds): the velocities' step
    float height = 0.0f, height_velocity = 0.0f;
    Vec3 anchor_velocity{};
  };
  // The new edge's start pose and the offsets (and the foot anchor) that
  // take the hub's shown pose to it, for the weights now set.
  void settle_hub(const HubState& hub, bool anchor);
  // The part of the anchor's move the root will have made by the edge's end
  // (the rest, if any, the next hub's anchor takes over).
  Vec3 anchor_move_by_edge_end() const;
  void rebuild_active();
  // Checks the weights (set_weights' errors) and writes them normalised into
  // `into` (laid out like Asset::members) over the edge's range.
  Status store_weights(int fat_edge, std::span<const float> weights,
                       std::vector<float>& into) const;
  float reference_rate() const;      // reference frames per output frame, at time_
  float rate_on_piece(int r) const;  // the same on reference piece [r, r + 1]
  void advance_root(float t0, float t1);
  // The blended root displacement from t0 to t1 in the character's frame at
  // t0 (x, z) and the heading change.
  void root_delta(float t0, float t1, float& dx, float& dz, float& dh) const;
  // Weights of control (u, v) or of a target for the current edge, written
  // in place; false when the edge has no parameter space.
  bool apply_control(float u, float v);
  // Resolves a target for `fat_edge` starting at the given floor position
  // and heading; uses aim_weights_ as scratch.
  // Both set_target()s; `then` may be null.
  Result<TargetReport> aim_at(Vec3 world_point, const Vec3* then, bool now);
  // The edge that plays after `fat_edge` ends, as things stand: the queued
  // action when it leaves that hub, else the hub's default.
  int edge_after(int fat_edge) const;
  // `then`: the target after it, or null (set_target).
  TargetReport resolve_target(int fat_edge, Vec3 world, Vec3 frame_position, float frame_heading,
                              const Vec3* then);
  // Where the root lands (start-frame floor position) when `fat_edge` plays
  // from its start to its end with `weights` (its members' count); `turn`
  // (may be null) receives the heading change by then.
  Vec3 edge_root_landing(int fat_edge, std::span<const float> weights, float* turn = nullptr) const;
  // The blend of the current edge at reference frame t; `start` (may alias
  // `out`) seeds the power iteration.
  // Buffers are structures of arrays like one frame of Asset::rotations.
  void blend_pose(float t, const float* start, float* out, float& height, int iterations);
  // The exact blend (what the power steps converge to), in the heaviest
  // member's hemisphere: for a new edge, whose blend nothing seeds well.
  void converged_blend(float t, float* out, float& height);
  void transition();
  void decay_offsets(float dt);
  // Foot locking on the pose just blended (see CharacterOptions).
  void lock_feet(float dt);
  // The blended contact label of every leg, from the frames blend_pose()
  // sampled last.
  void blended_contacts(float* out) const;
  // Every leg's contact joint on the floor, the root placed where it is,
  // for a structure-of-arrays pose.
  void pose_feet(const std::vector<float>& pose, Vec3* out);
  void leg_globals();  // globals_ of ik_joints_ from rotations_
  void follow_control(float dt);
  int next_edge() const;
  Event& raise(EventType type, int fat_edge, int hub);  // a slot (a dummy when full)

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
  bool extrapolating_ = false;  // a negative weight is active

  Vec3 root_position_{};
  float heading_ = 0.0f;
  RootMotion root_motion_;
  float height_ = 0.0f;
  std::size_t stride_ = 0;  // Asset::joint_stride()
  std::vector<float> raw_;  // last blend without offsets (structure of arrays)
  std::vector<float> accumulator_;
  std::vector<float> scratch_a_, scratch_b_, scratch_c_;
  std::vector<float> moments_;  // 10 per joint: Σ w q qᵀ (converged_blend)
  // Per joint: its offset's half-life level (inertialization_halflife times
  // 2^(level/2)), whether it is the root or on a leg, and this frame's
  // spring constants from its level.
  static constexpr int kOffsetLevels = 5;
  std::vector<std::uint8_t> offset_level_, leg_joint_;
  int leg_level_ = 0, slowest_level_ = 0;
  std::vector<float> level_y_, level_e_;
  // The blend and the offsets as the update found them, and whether it
  // crossed a hub: what bound_offset_steps() measures a frame's turn by.
  std::vector<float> raw_before_, offset_before_, step_excess_;
  bool crossed_hub_ = false;
  void bound_offset_steps(float dt);
  float level_damping(int level) const;
  void choose_offset_levels();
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
  // The floor move the root still owes the hub's foot anchor (world, y = 0),
  // on the offsets' spring, and its velocity (anchor_feet_at_hubs).
  Vec3 anchor_left_{}, anchor_velocity_{};
  // Where the current edge's blended root path starts: the edge's start
  // position plus the part of its anchor's move made by the edge's end (the
  // frame targets on this edge resolve in).
  Vec3 edge_path_start_{};
  std::vector<Vec3> hub_feet_;       // 4 per leg: shown, its velocity, scratch
  std::vector<float> hub_shown_;     // the pose a hub shows (structure of arrays)
  std::vector<float> hub_velocity_;  // its velocity (rotation vectors, like offset_)
  std::vector<float> hub_contacts_;  // per leg: the new blend's labels, then the old one's

  std::vector<Transform> globals_;

  // Foot locking, per leg: the blended label, whether planted and where,
  // the blend's contact position last update, the release offset (shown =
  // blend + offset while not planted) and its velocity.
  struct Foot {
    float contact = 0.0f;
    bool planted = false;
    bool seen = false;
    bool armed = true;             // may plant at the next touch-down
    bool moves_later_leg = false;  // a later leg hangs below this hip
    Vec3 lock{}, last{}, offset{}, offset_velocity{};
    // The IK's knee angle over the blend's last update (radians).
    float knee_correction = 0.0f;
    // Last frame's shown and blended knee angles (radians; -1: unknown).
    float last_knee = -1.0f, last_blend_knee = 0.0f;
  };
  std::vector<Foot> feet_;
  // The joints from the root down to every leg's contact joint, each after
  // its parent: the forward kinematics foot locking needs.
  std::vector<std::int32_t> ik_joints_;

  // Control and targets.
  bool control_on_ = false;
  float control_u_ = 0.0f, control_v_ = 0.0f;  // requested
  bool control_settled_ = true;                // the current edge's weights are the control's
  std::vector<float> control_goal_;            // the control's weights for the current edge
  std::vector<float> weight_speed_;            // the weights' spring velocities
  std::vector<float> aim_weights_;             // scratch of resolve_target
  std::vector<float> member_turn_;             // scratch of resolve_target
  bool target_pending_ = false;
  Vec3 target_{};
  bool target_has_then_ = false;
  Vec3 target_then_{};
  TargetReport target_report_;
  Vec3 edge_start_position_{};
  float edge_start_heading_ = 0.0f;
  std::vector<const ParameterSpace*> spaces_;  // per fat edge, or null

  bool control_box_clamped_ = false;  // set_control() clamped its (u, v)

  std::array<Event, kEventCapacity> events_{};
  Event dropped_event_{};
  int event_count_ = 0, events_dropped_ = 0;
  bool events_from_create_ = true;  // the first update keeps create()'s events
  float event_time_ = 0.0f;         // seconds into the current update

  double clock_ = 0.0, edge_start_clock_ = 0.0;
  std::uint64_t edges_started_ = 0;
};

}  // namespace fg::rt
