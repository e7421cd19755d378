#include "fatgraph/runtime/character.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fatgraph/core/assert.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/runtime/blend.h"
#include "fatgraph/runtime/forward_kinematics_job.h"
#include "fatgraph/runtime/two_bone_ik.h"
#include "pose_kernels.h"
#include "quat_ops.h"

namespace fg::rt {

namespace {

// Rotation about +Y by `angle`: x' = c x + s z, z' = -s x + c z.
Quat yaw_rotation(float angle) {
  return {std::cos(0.5f * angle), 0.0f, std::sin(0.5f * angle), 0.0f};
}

// An angle brought into (-pi, pi].
float wrap_angle(float a) {
  constexpr float kPi = 3.14159265358979f;
  if (a > kPi || a <= -kPi) {
    // Near the range (every heading an update makes) the float formula;
    // far out (a caller's set_root(p, 1e30f)) the product 2 pi floor(...)
    // keeps none of the angle's digits, and std::remainder is exact.
    if (std::fabs(a) <= 64.0f * kPi)
      a -= 2.0f * kPi * std::floor((a + kPi) / (2.0f * kPi));
    else
      a = static_cast<float>(std::remainder(static_cast<double>(a), 6.283185307179586));
  }
  if (a > kPi) a -= 2.0f * kPi;    // the double remainder's float rounding
  if (a <= -kPi) a += 2.0f * kPi;  // floor's rounding at the boundary
  return a;
}

// Past this many half-lives an offset is below 1e-3 of where it started
// (critically damped: (1 + y t) e^(-y t) at y t = 8.3) and is dropped.
constexpr float kOffsetLifeHalflives = 12.0f;
// Rotation `j` of a structure-of-arrays pose buffer.
inline Quat soa_get(const std::vector<float>& b, std::size_t stride, std::size_t j) {
  return {b[j], b[stride + j], b[2 * stride + j], b[3 * stride + j]};
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(FATGRAPH_NO_CLONES)
// One build, wider vectors where the CPU has them. No FMA contraction (ISO
// mode), so every clone gives bit-identical results.
#define FG_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FG_SIMD_CLONES
#endif

// Critically damped decay of every offset (see decay_offsets), all on one
// spring constant y with e = exp(-y dt).
FG_SIMD_CLONES void decay_all(float* __restrict x, float* __restrict v, std::size_t n, float y,
                              float dt, float e) {
  for (std::size_t i = 0; i < n; ++i) {
    const float k = v[i] + x[i] * y;
    x[i] = (x[i] + k * dt) * e;
    v[i] = (v[i] - k * (y * dt)) * e;
  }
}

// The same with each joint on its own spring: joint j on y[j], with
// e[j] = exp(-y[j] dt); x and v hold 3 components, stride apart.
FG_SIMD_CLONES void decay_joints(float* __restrict x, float* __restrict v, std::size_t stride,
                                 const float* __restrict y, const float* __restrict e, float dt) {
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t j = 0; j < stride; ++j) {
      const std::size_t i = c * stride + j;
      const float k = v[i] + x[i] * y[j];
      x[i] = (x[i] + k * dt) * e[j];
      v[i] = (v[i] - k * (y[j] * dt)) * e[j];
    }
}

// Per joint, by how much the frame's turn may exceed `cap`: the blend's
// turn (from its chord, 2 sin(θ/2), times 1.1, which is at least θ below
// 1.5 rad) plus the offset's change; at most 0 for joints surely within.
FG_SIMD_CLONES void offset_step_excess(const float* __restrict raw, const float* __restrict before,
                                       const float* __restrict off,
                                       const float* __restrict off_before, float cap,
                                       float* __restrict excess, std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    const float d = raw[j] * before[j] + raw[stride + j] * before[stride + j] +
                    raw[2 * stride + j] * before[2 * stride + j] +
                    raw[3 * stride + j] * before[3 * stride + j];
    const float chord = 2.0f * std::sqrt(std::max(0.0f, 1.0f - d * d));
    const float dx = off[j] - off_before[j], dy = off[stride + j] - off_before[stride + j],
                dz = off[2 * stride + j] - off_before[2 * stride + j];
    excess[j] = 1.1f * chord + std::sqrt(dx * dx + dy * dy + dz * dz) - cap;
  }
}

// out = exp(offset) * raw for every joint (quat_exp_fast's polynomial, valid
// for offsets below 1 rad; larger ones are done one by one after).
FG_SIMD_CLONES void apply_offsets(const float* __restrict raw, const float* __restrict off,
                                  float* __restrict out, std::size_t stride) {
  for (std::size_t j = 0; j < stride; ++j) {
    const float ox = off[j], oy = off[stride + j], oz = off[2 * stride + j];
    const float h2 = 0.25f * (ox * ox + oy * oy + oz * oz);
    const float c = 1.0f - h2 * (0.5f - h2 * (1.0f / 24.0f - h2 * (1.0f / 720.0f)));
    const float s =
        0.5f * (1.0f - h2 * (1.0f / 6.0f - h2 * (1.0f / 120.0f - h2 * (1.0f / 5040.0f))));
    const float ew = c, ex = ox * s, ey = oy * s, ez = oz * s;
    const float rw = raw[j], rx = raw[stride + j], ry = raw[2 * stride + j],
                rz = raw[3 * stride + j];
    out[j] = ew * rw - ex * rx - ey * ry - ez * rz;
    out[stride + j] = ew * rx + ex * rw + ey * rz - ez * ry;
    out[2 * stride + j] = ew * ry - ex * rz + ey * rw + ez * rx;
    out[3 * stride + j] = ew * rz + ex * ry - ey * rx + ez * rw;
  }
}

inline Vec3 get3(const std::vector<float>& b, std::size_t stride, std::size_t j) {
  return {b[j], b[stride + j], b[2 * stride + j]};
}
inline void soa_set(std::vector<float>& b, std::size_t stride, std::size_t j, Quat q) {
  b[j] = q.w;
  b[stride + j] = q.x;
  b[2 * stride + j] = q.y;
  b[3 * stride + j] = q.z;
}
inline void set3(std::vector<float>& b, std::size_t stride, std::size_t j, Vec3 v) {
  b[j] = v.x;
  b[stride + j] = v.y;
  b[2 * stride + j] = v.z;
}

// Safety bound on time-map pieces walked in one update: a second at 30 fps
// crosses about 30; only an absurd asset (slopes near 0) comes near this.
constexpr int kMaxPiecesPerUpdate = 1 << 16;

// The plane point straight above or below floor position (x, z) on a
// plane that is not upright; `fallback` when the plane is too steep.
PlanePoint floor_to_plane(const ParameterSpace& space, Vec3 position, PlanePoint fallback) {
  const Vec3 u = space.axis_u, v = space.axis_v;
  const float det = u.x * v.z - v.x * u.z;
  if (std::fabs(det) < 0.2f) return fallback;
  const float dx = position.x - space.origin.x, dz = position.z - space.origin.z;
  return {(dx * v.z - v.x * dz) / det, (u.x * dz - dx * u.z) / det};
}

// Plays of the root's path a target resolution may take to correct its aim
// (each costs the edge's reference frames times its non-zero members).
constexpr int kTargetRefinements = 6;

// Target resolutions a hub's foot anchor may take (each resolution moves the
// anchor, which moves the aim); the anchor has settled once a resolution
// moves it less than kAnchorSettled times the height.
constexpr int kAnchorRefinements = 4;
constexpr float kAnchorSettled = 1e-3f;
// Heights per second: the fastest a foot may move relative to the root
// and still count as standing for the anchor's velocity (the contact speed
// of offline/motion_quality.h's skating measure, about 0.85 m/s).
constexpr float kStandingFootSpeed = 0.5f;

// The longest glide of a foot that touches down moving (times the height).
constexpr float kMostGlide = 0.03f;
// A released foot this close to the blend (times the height) is settled.
constexpr float kSettled = 5e-4f;
// A foot torn from its lock may plant again once its release has brought it
// within this share of foot_unlock_distance of the blend's foot: it can then
// drift half that distance before it tears again, so a blend that drags a
// standing foot along locks and tears every few tenths of a second, not
// every frame. Waiting instead for the label to fall and rise left a
// standing batter's feet unlocked for good after one tear (docs/foot_locking.md).
constexpr float kRearmShare = 0.5f;

}  // namespace

Result<Character> Character::create(const Asset& asset, const CharacterOptions& options) {
  // Everything below indexes the asset's tables without checks; only a
  // validated asset makes that safe.
  if (!asset.checked())
    return Error{"", 0,
                 "the asset is unchecked (make it with Asset::build, load_asset or the "
                 "compiler)",
                 ErrorCode::kInvalidArgument, "asset"};
  if (options.start_hub < 0 || options.start_hub >= static_cast<int>(asset.hubs().size()))
    return Error{"", 0,
                 "start hub " + std::to_string(options.start_hub) +
                     " does not exist (the asset has " + std::to_string(asset.hubs().size()) +
                     " hubs)",
                 ErrorCode::kInvalidArgument, "start_hub"};
  if (!(std::isfinite(options.inertialization_halflife) &&
        options.inertialization_halflife >= 0.0f))
    return Error{"", 0, "the inertialization half-life must be finite and >= 0",
                 ErrorCode::kInvalidArgument, "inertialization_halflife"};
  if (!(std::isfinite(options.inertialization_acceleration) &&
        options.inertialization_acceleration >= 0.0f))
    return Error{"", 0, "the inertialization acceleration must be finite and >= 0",
                 ErrorCode::kInvalidArgument, "inertialization_acceleration"};
  if (!(options.max_negative_weight >= 0.0f && options.max_negative_weight <= 1.0f))
    return Error{"", 0, "the most negative weight must be between 0 and 1",
                 ErrorCode::kInvalidArgument, "max_negative_weight"};
  if (options.blend_iterations < 1 || options.blend_iterations > kMaxBlendIterations)
    return Error{"", 0,
                 "blend iterations must be between 1 and " + std::to_string(kMaxBlendIterations),
                 ErrorCode::kInvalidArgument, "blend_iterations"};
  if (!(std::isfinite(options.control_halflife) && options.control_halflife >= 0.0f))
    return Error{"", 0, "the control half-life must be finite and >= 0",
                 ErrorCode::kInvalidArgument, "control_halflife"};
  if (!is_finite(options.start_position) || !std::isfinite(options.start_heading))
    return Error{"", 0, "the start position and heading must be finite",
                 ErrorCode::kInvalidArgument, "start_position"};
  if (options.start_edge < -1 || options.start_edge >= static_cast<int>(asset.fat_edges().size()))
    return Error{"", 0, "start edge " + std::to_string(options.start_edge) + " does not exist",
                 ErrorCode::kInvalidArgument, "start_edge"};
  for (const auto& [value, field] :
       {std::pair{options.foot_release_halflife, "foot_release_halflife"},
        std::pair{options.foot_plant_halflife, "foot_plant_halflife"},
        std::pair{options.foot_unlock_distance, "foot_unlock_distance"},
        std::pair{options.foot_knee_rate, "foot_knee_rate"}})
    if (!(std::isfinite(value) && value > 0.0f))
      return Error{"", 0, std::string(field) + " must be finite and > 0",
                   ErrorCode::kInvalidArgument, field};

  Character c;
  c.asset_ = &asset;
  c.options_ = options;
  c.joints_ = asset.joint_count();
  const auto joints = static_cast<std::size_t>(c.joints_);
  const auto members = static_cast<std::size_t>(asset.max_members());
  c.weights_.assign(asset.members().size(), 0.0f);
  for (const FatEdge& e : asset.fat_edges())
    c.weights_[static_cast<std::size_t>(e.first_member + e.reference)] = 1.0f;
  c.pending_weights_.assign(asset.members().size(), 0.0f);
  c.pending_.assign(asset.fat_edges().size(), 0);
  c.default_action_.resize(asset.hubs().size());
  for (std::size_t h = 0; h < asset.hubs().size(); ++h)
    c.default_action_[h] = asset.hubs()[h].out_edges[0];
  c.active_.reserve(members);
  c.active_weight_.reserve(members);
  c.sample_frame_.resize(members);
  c.sample_fraction_.resize(members);
  c.stride_ = static_cast<std::size_t>(asset.joint_stride());
  for (std::vector<float>* b :
       {&c.raw_, &c.accumulator_, &c.scratch_a_, &c.scratch_b_, &c.scratch_c_})
    b->assign(4 * c.stride_, 0.0f);
  c.rotations_.resize(joints);
  c.offset_.assign(3 * c.stride_, 0.0f);
  c.offset_velocity_.assign(3 * c.stride_, 0.0f);
  c.shown_.assign(4 * c.stride_, 0.0f);
  c.moments_.assign(10 * c.stride_, 0.0f);
  c.offset_level_.assign(c.stride_, 0);
  c.level_y_.assign(c.stride_, 0.0f);
  c.level_e_.assign(c.stride_, 0.0f);
  c.raw_before_.assign(4 * c.stride_, 0.0f);
  c.offset_before_.assign(3 * c.stride_, 0.0f);
  c.step_excess_.assign(c.stride_, 0.0f);
  c.leg_joint_.assign(c.stride_, 0);
  c.leg_joint_[0] = 1;  // the root: it carries the legs
  for (const Leg& l : asset.legs()) {
    const int above = asset.skeleton().parents[static_cast<std::size_t>(l.hip)];
    for (int j = l.contact; j >= 0 && j != above;
         j = asset.skeleton().parents[static_cast<std::size_t>(j)])
      c.leg_joint_[static_cast<std::size_t>(j)] = 1;
  }
  c.globals_.resize(joints);
  c.root_position_ = {options.start_position.x, 0.0f, options.start_position.z};
  c.heading_ = options.start_heading;
  c.control_goal_.assign(members, 0.0f);
  c.weight_speed_.assign(members, 0.0f);
  c.aim_weights_.assign(members, 0.0f);
  c.member_turn_.assign(members, 0.0f);
  c.feet_.resize(asset.legs().size());
  c.hub_feet_.resize(4 * asset.legs().size());
  c.hub_contacts_.resize(2 * asset.legs().size());
  c.hub_shown_.assign(4 * c.stride_, 0.0f);
  c.hub_velocity_.assign(3 * c.stride_, 0.0f);
  for (const Leg& leg : asset.legs()) {
    // Root first, then down each leg: the path from the root to the contact
    // joint, less the joints an earlier leg already listed.
    const std::size_t start = c.ik_joints_.size();
    for (int j = leg.contact; j >= 0; j = asset.skeleton().parents[static_cast<std::size_t>(j)])
      if (std::find(c.ik_joints_.begin(), c.ik_joints_.begin() + static_cast<std::ptrdiff_t>(start),
                    j) == c.ik_joints_.begin() + static_cast<std::ptrdiff_t>(start))
        c.ik_joints_.push_back(j);
    std::reverse(c.ik_joints_.begin() + static_cast<std::ptrdiff_t>(start), c.ik_joints_.end());
  }
  for (std::size_t l = 0; l < asset.legs().size(); ++l)
    for (std::size_t k = l + 1; k < asset.legs().size(); ++k)
      for (int j = asset.legs()[k].contact; j >= 0;
           j = asset.skeleton().parents[static_cast<std::size_t>(j)])
        c.feet_[l].moves_later_leg |= j == asset.legs()[l].hip;
  c.spaces_.resize(asset.fat_edges().size());
  for (std::size_t k = 0; k < asset.fat_edges().size(); ++k)
    c.spaces_[k] = find_parameter_space(asset, static_cast<int>(k));

  c.announce_edge(c.start_edge(options.start_edge >= 0
                                   ? options.start_edge
                                   : c.default_action_[static_cast<std::size_t>(options.start_hub)],
                               false));
  float height = 0.0f;
  c.converged_blend(0.0f, c.raw_.data(), height);
  c.update(0.0f);
  return c;
}

Status Character::store_weights(int fat_edge, std::span<const float> weights,
                                std::vector<float>& into) const {
  if (fat_edge < 0 || fat_edge >= static_cast<int>(asset_->fat_edges().size()))
    return Error{"", 0, "fat edge " + std::to_string(fat_edge) + " does not exist",
                 ErrorCode::kInvalidArgument};
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(fat_edge)];
  if (static_cast<int>(weights.size()) != e.member_count)
    return Error{"", 0,
                 "fat edge " + std::to_string(fat_edge) + " has " + std::to_string(e.member_count) +
                     " members, " + std::to_string(weights.size()) + " weights given",
                 ErrorCode::kInvalidArgument};
  double sum = 0.0;
  for (float w : weights) {
    if (!(std::isfinite(w) && w >= -options_.max_negative_weight))
      return Error{
          "", 0,
          options_.max_negative_weight > 0.0f
              ? "weights must be finite and >= -" + std::to_string(options_.max_negative_weight)
              : std::string("weights must be finite and >= 0"),
          ErrorCode::kInvalidArgument};
    sum += w;
  }
  if (!(sum > 0.0) || !std::isfinite(sum))
    return Error{"", 0, "the weights are all 0 (or their sum is not positive)",
                 ErrorCode::kInvalidArgument};
  for (std::size_t i = 0; i < weights.size(); ++i)
    into[static_cast<std::size_t>(e.first_member) + i] = static_cast<float>(weights[i] / sum);
  return Ok{};
}

Status Character::set_weights_at_next_start(int fat_edge, std::span<const float> weights) {
  if (Status s = store_weights(fat_edge, weights, pending_weights_); !s) return s;
  pending_[static_cast<std::size_t>(fat_edge)] = 1;
  return Ok{};
}

Status Character::set_weights(int fat_edge, std::span<const float> weights) {
  if (Status s = store_weights(fat_edge, weights, weights_); !s) return s;
  if (fat_edge == edge_) rebuild_active();
  return Ok{};
}

Status Character::queue_action(int fat_edge) {
  if (fat_edge < -1 || fat_edge >= static_cast<int>(asset_->fat_edges().size()))
    return Error{"", 0, "fat edge " + std::to_string(fat_edge) + " does not exist",
                 ErrorCode::kInvalidArgument};
  queued_ = fat_edge;
  return Ok{};
}

Status Character::set_default_action(int hub, int fat_edge) {
  if (hub < 0 || hub >= static_cast<int>(asset_->hubs().size()))
    return Error{"", 0, "hub " + std::to_string(hub) + " does not exist",
                 ErrorCode::kInvalidArgument};
  if (fat_edge < 0 || fat_edge >= static_cast<int>(asset_->fat_edges().size()) ||
      asset_->fat_edges()[static_cast<std::size_t>(fat_edge)].from_hub != hub)
    return Error{
        "", 0,
        "fat edge " + std::to_string(fat_edge) + " does not leave hub " + std::to_string(hub),
        ErrorCode::kInvalidArgument};
  default_action_[static_cast<std::size_t>(hub)] = fat_edge;
  return Ok{};
}

bool Character::apply_control(float u, float v) {
  const ParameterSpace* space = spaces_[static_cast<std::size_t>(edge_)];
  if (!space) return false;
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(edge_)];
  control_weights(
      *asset_, *space, u, v,
      std::span<float>(weights_.data() + e.first_member, static_cast<std::size_t>(e.member_count)));
  return true;
}

Status Character::set_control(float u, float v) {
  if (!std::isfinite(u) || !std::isfinite(v))
    return Error{"", 0, "the control must be finite", ErrorCode::kInvalidArgument};
  const bool was_on = control_on_;
  control_on_ = true;
  const float cu = std::clamp(u, -1.0f, 1.0f), cv = std::clamp(v, -1.0f, 1.0f);
  control_box_clamped_ = cu != u || cv != v;
  if (was_on && cu == control_u_ && cv == control_v_) return Ok{};
  control_u_ = cu;
  control_v_ = cv;
  if (!was_on || options_.control_halflife <= 0.0f) {
    if (apply_control(control_u_, control_v_)) rebuild_active();
  } else {
    control_settled_ = false;  // follow_control() carries the weights there
  }
  return Ok{};
}

TargetReport Character::resolve_target(int fat_edge, Vec3 world, Vec3 frame_position,
                                       float frame_heading, const Vec3* then) {
  // World to the edge's start frame: undo the position, then the heading
  // (the inverse of the turn advance_root applies).
  const ParameterSpace& space = *spaces_[static_cast<std::size_t>(fat_edge)];
  const float c = std::cos(frame_heading), s = std::sin(frame_heading);
  auto to_local = [&](Vec3 w) {
    const Vec3 d = w - frame_position;
    return Vec3{c * d.x - s * d.z, d.y, s * d.x + c * d.z};
  };
  const Vec3 local = to_local(world);
  auto to_world = [&](Vec3 e) {
    return frame_position + Vec3{c * e.x + s * e.z, e.y, -s * e.x + c * e.z};
  };
  TargetReport r;
  r.fat_edge = fat_edge;
  r.resolved = true;
  r.edge_serial = edges_started_;
  r.target = world;
  const PlanePoint p = position_to_plane(space, local, &r.off_plane);
  PlanePoint q;
  aim(*asset_, space, p, r.u, r.v, q, r.outside);
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(fat_edge)];
  if (!is_locomotion_space(*asset_, space)) {
    r.expected = to_world(plane_to_position(space, q));
    r.expected_heading = frame_heading;  // not steered: see TargetReport
    return r;
  }
  // A locomotion space (the root at the edge's end): the grid's weights
  // land near, not on, their plane point (blending is not linear in the
  // weights), so the aim is corrected by playing the root's path: from the
  // grid's aim, fixed-point steps move the aimed point by the landing's
  // error from the goal's plane point (p, not its clamp q: a control the
  // grid marks unreachable may still land nearer), and the control that
  // lands nearest is kept. `expected` is where that control's blend lands,
  // which is where the played root ends.
  // Root positions are compared on the floor: a target's height (often 0)
  // and the plane's slight tilt must not move its plane point.
  const std::span<float> w(aim_weights_.data(), static_cast<std::size_t>(e.member_count));
  struct Landing {
    float u = 0.0f, v = 0.0f, error = INFINITY, heading = 0.0f;
    Vec3 at{};
  };
  auto land_on = [&](PlanePoint goal, float u0, float v0) {
    Landing best;
    PlanePoint aimed{};
    for (int step = 0; step < kTargetRefinements; ++step) {
      float u = u0, v = v0;
      if (step > 0) {
        plane_to_control(space, aimed, u, v);
        u = std::clamp(u, -1.0f, 1.0f);
        v = std::clamp(v, -1.0f, 1.0f);
      }
      control_weights(*asset_, space, u, v, w);
      float heading = 0.0f;
      const Vec3 landing = edge_root_landing(fat_edge, w, &heading);
      const PlanePoint l = floor_to_plane(space, landing, position_to_plane(space, landing));
      const float ea = goal.a - l.a, eb = goal.b - l.b;
      const float error = std::sqrt(ea * ea + eb * eb);
      if (error < best.error) best = {u, v, error, heading, landing};
      if (error < 1e-3f * asset_->height()) break;
      // From the control actually used (a clamped one does not wander off).
      const PlanePoint used = control_to_plane(space, u, v);
      aimed = {used.a + ea, used.b + eb};
    }
    return best;
  };
  const PlanePoint goal = floor_to_plane(space, local, p);
  Landing best = land_on(goal, r.u, r.v);
  r.outside = best.error;
  // With the target after this one (`then`): a landing that misses this
  // target a little but faces so that the next edge reaches the next one
  // may be worth more than a landing on it from which the next is out of
  // reach (a circle walked step by step otherwise zigzags its heading and
  // drifts off; docs/parameterization.md, "Targets ahead"). The cost of a landing is
  // its squared floor distance from the target plus the squared distance
  // by which the next target lies outside the next edge's sample hull, seen
  // from the landing; the grid's reachable points are the candidates, and
  // the best is landed on exactly as above.
  // Only from one locomotion space to another: the next target is a root
  // position there too.
  const ParameterSpace* next_space =
      then ? spaces_[static_cast<std::size_t>(edge_after(fat_edge))] : nullptr;
  if (next_space && !is_locomotion_space(*asset_, *next_space)) next_space = nullptr;
  if (next_space) {
    const Vec3 next = to_local(*then);
    const Vec3 target_floor{local.x, 0.0f, local.z};
    auto cost = [&](Vec3 landing, float heading) {
      const float dx = landing.x - target_floor.x, dz = landing.z - target_floor.z;
      const float ch = std::cos(heading), sh = std::sin(heading);
      const float nx = next.x - landing.x, nz = next.z - landing.z;
      const Vec3 seen{ch * nx - sh * nz, next_space->origin.y, sh * nx + ch * nz};
      const PlanePoint np = floor_to_plane(*next_space, seen, position_to_plane(*next_space, seen));
      // The samples' hull, not the grid's reachable cells: the landing's
      // refinement reaches well past those (measured on CMU 144's circle,
      // docs/parameterization.md), and a miss counted there trades for nothing.
      float beyond = 0.0f;
      (void)nearest_hull_point(*asset_, *next_space, np, beyond);
      return dx * dx + dz * dz + beyond * beyond;
    };
    // Each member's turn over the whole edge: a grid point's blend turns by
    // their weighted sum (turns blend linearly, piece by piece).
    // (A member's time map runs from its first frame to its last.)
    for (int i = 0; i < e.member_count; ++i) {
      const Segment& seg = asset_->segments()[static_cast<std::size_t>(
          asset_->members()[static_cast<std::size_t>(e.first_member + i)].segment)];
      member_turn_[static_cast<std::size_t>(i)] =
          asset_->roots()[static_cast<std::size_t>(seg.first_frame + seg.frame_count - 1)].heading -
          asset_->roots()[static_cast<std::size_t>(seg.first_frame)].heading;
    }
    const float on_target = cost(best.at, best.heading);
    float cheapest = on_target;
    PlanePoint chosen{};
    const GridPoint* points = asset_->grid_points().data() + space.first_point;
    const GridEntry* entries = asset_->grid_entries().data();
    for (int k = 0; k < space.grid * space.grid; ++k) {
      const GridPoint& g = points[k];
      if (g.kind == 1) continue;
      float heading = 0.0f;
      for (int x = g.first; x < g.first + g.count; ++x)
        heading += entries[x].weight * member_turn_[static_cast<std::size_t>(entries[x].member)];
      const Vec3 at = plane_to_position(space, g.reached);
      // The distance from the target alone already costs more: skipped
      // before the next edge's miss is looked up.
      const float ax = at.x - target_floor.x, az = at.z - target_floor.z;
      if (ax * ax + az * az >= cheapest) continue;
      const float cg = cost({at.x, 0.0f, at.z}, heading);
      if (cg < cheapest) {
        cheapest = cg;
        chosen = g.reached;
      }
    }
    if (cheapest < on_target) {
      float u, v;
      plane_to_control(space, chosen, u, v);
      const Vec3 at = plane_to_position(space, chosen);
      const Landing ahead = land_on(floor_to_plane(space, at, chosen), std::clamp(u, -1.0f, 1.0f),
                                    std::clamp(v, -1.0f, 1.0f));
      if (cost(ahead.at, ahead.heading) < on_target) {
        best = ahead;
        const PlanePoint l = floor_to_plane(space, best.at, position_to_plane(space, best.at));
        r.outside = std::hypot(goal.a - l.a, goal.b - l.b);
      }
    }
  }
  r.u = best.u;
  r.v = best.v;
  // The landing's height is the plane's at that point (the root's height at
  // the edge's end is not steered).
  const PlanePoint lp = floor_to_plane(space, best.at, position_to_plane(space, best.at));
  const Vec3 on_plane = plane_to_position(space, lp);
  r.expected = to_world({best.at.x, on_plane.y, best.at.z});
  r.expected_heading = frame_heading + best.heading;
  return r;
}

Result<TargetReport> Character::set_target(Vec3 world_point, bool now) {
  return aim_at(world_point, nullptr, now);
}

Result<TargetReport> Character::set_target(Vec3 world_point, Vec3 then_point, bool now) {
  if (!is_finite(then_point))
    return Error{"", 0, "the target after the target must be finite", ErrorCode::kInvalidArgument};
  return aim_at(world_point, &then_point, now);
}

Result<TargetReport> Character::aim_at(Vec3 world_point, const Vec3* then, bool now) {
  if (!is_finite(world_point))
    return Error{"", 0, "the target must be finite", ErrorCode::kInvalidArgument};
  if (now) {
    if (!spaces_[static_cast<std::size_t>(edge_)])
      return Error{"", 0, "fat edge " + std::to_string(edge_) + " has no parameter space to aim",
                   ErrorCode::kInvalidArgument};
    target_report_ =
        resolve_target(edge_, world_point, edge_path_start_, edge_start_heading_, then);
    apply_control(target_report_.u, target_report_.v);
    rebuild_active();
    return target_report_;
  }
  target_pending_ = true;
  target_ = world_point;
  target_has_then_ = then != nullptr;
  if (then) target_then_ = *then;
  // A prediction: the next edge as if it started where this one should end.
  const int next = next_edge();
  TargetReport r;
  r.fat_edge = next;
  r.target = world_point;
  if (spaces_[static_cast<std::size_t>(next)]) {
    Vec3 end;
    float heading;
    predicted_edge_end(end, heading);
    r = resolve_target(next, world_point, end, heading, then);
    r.resolved = false;
  }
  return r;
}

int Character::edge_after(int fat_edge) const {
  const int to = asset_->fat_edges()[static_cast<std::size_t>(fat_edge)].to_hub;
  if (queued_ >= 0 && queued_ != fat_edge &&
      asset_->fat_edges()[static_cast<std::size_t>(queued_)].from_hub == to)
    return queued_;
  return default_action_[static_cast<std::size_t>(to)];
}

void Character::predicted_edge_end(Vec3& position, float& heading) const {
  // Integrated as update() does, a reference frame at a time (one step over
  // the whole edge would blend the members' end points, which misses when
  // they turn differently).
  position = root_position_ + anchor_move_by_edge_end();
  heading = heading_;
  for (float t = time_; t < static_cast<float>(ref_last_);) {
    const float next = std::min(std::floor(t) + 1.0f, static_cast<float>(ref_last_));
    float dx, dz, dh;
    root_delta(t, next, dx, dz, dh);
    const float c = std::cos(heading), s = std::sin(heading);
    position.x += c * dx + s * dz;
    position.z += -s * dx + c * dz;
    heading += dh;
    t = next;
  }
  position.y = 0.0f;
}

float Character::reference_speed() const {
  return reference_rate() * static_cast<float>(asset_->fps());
}

int Character::hub() const { return asset_->fat_edges()[static_cast<std::size_t>(edge_)].from_hub; }

void Character::rebuild_active() {
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(edge_)];
  active_.clear();
  active_weight_.clear();
  extrapolating_ = false;
  for (int i = 0; i < e.member_count; ++i) {
    const int m = e.first_member + i;
    const float w = weights_[static_cast<std::size_t>(m)];
    if (w != 0.0f) {  // negative ones extrapolate
      active_.push_back(m);
      active_weight_.push_back(w);
      extrapolating_ = extrapolating_ || w < 0.0f;
    }
  }
}

Character::EdgeStart Character::start_edge(int fat_edge, bool transition) {
  if (transition)
    ++edges_started_;
  else
    edges_started_ = 1;
  edge_ = fat_edge;
  time_ = 0.0f;
  ref_last_ = asset_->reference_segment(edge_).frame_count - 1;
  if (pending_[static_cast<std::size_t>(edge_)]) {
    pending_[static_cast<std::size_t>(edge_)] = 0;
    const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(edge_)];
    std::copy_n(pending_weights_.begin() + e.first_member, e.member_count,
                weights_.begin() + e.first_member);
  }
  edge_start_position_ = {root_position_.x, 0.0f, root_position_.z};
  edge_path_start_ = edge_start_position_;  // until a hub's anchor moves it
  edge_start_heading_ = heading_;
  const ParameterSpace* space = spaces_[static_cast<std::size_t>(edge_)];
  bool resolved = false, clamped = false;
  float clamped_by = 0.0f;
  if (target_pending_ && space) {
    target_pending_ = false;
    target_report_ = resolve_target(edge_, target_, edge_start_position_, edge_start_heading_,
                                    target_has_then_ ? &target_then_ : nullptr);
    apply_control(target_report_.u, target_report_.v);
    resolved = true;
  } else if (control_on_) {
    apply_control(control_u_, control_v_);
    if (space) {
      const PlanePoint p = control_to_plane(*space, control_u_, control_v_);
      clamped = control_box_clamped_ || !is_reachable(*asset_, *space, p);
      if (clamped) nearest_hull_point(*asset_, *space, p, clamped_by);
    }
  }
  control_settled_ = true;
  std::fill(weight_speed_.begin(), weight_speed_.end(), 0.0f);
  rebuild_active();
  edge_start_clock_ = clock_;
  return {resolved, clamped, clamped_by};
}

void Character::announce_edge(const EdgeStart& start) {
  Event& started = raise(EventType::kEdgeStarted, edge_, hub());
  started.member_count = static_cast<int>(active_.size());
  // The heaviest kEventMembers, heaviest first (selection: the count is small).
  for (int slot = 0; slot < std::min(started.member_count, kEventMembers); ++slot) {
    int best = -1;
    for (int k = 0; k < started.member_count; ++k) {
      bool taken = false;
      for (int t = 0; t < slot && !taken; ++t)
        taken =
            started.members[static_cast<std::size_t>(t)] == active_[static_cast<std::size_t>(k)];
      if (!taken && (best < 0 || std::fabs(active_weight_[static_cast<std::size_t>(k)]) >
                                     std::fabs(active_weight_[static_cast<std::size_t>(best)])))
        best = k;
    }
    started.members[static_cast<std::size_t>(slot)] = active_[static_cast<std::size_t>(best)];
    started.weights[static_cast<std::size_t>(slot)] =
        active_weight_[static_cast<std::size_t>(best)];
  }
  if (start.resolved) {
    Event& e = raise(EventType::kTargetResolved, edge_, hub());
    e.u = target_report_.u;
    e.v = target_report_.v;
    e.outside = target_report_.outside;
    e.expected = target_report_.expected;
  }
  if (start.clamped) {
    Event& e = raise(EventType::kControlClamped, edge_, hub());
    e.u = control_u_;
    e.v = control_v_;
    e.outside = start.clamped_by;
  }
}

Event& Character::raise(EventType type, int fat_edge, int hub) {
  Event* e = &dropped_event_;
  if (event_count_ < kEventCapacity)
    e = &events_[static_cast<std::size_t>(event_count_++)];
  else
    ++events_dropped_;
  *e = Event{};
  e->type = type;
  e->time = event_time_;
  e->fat_edge = fat_edge;
  e->hub = hub;
  e->edge_serial = edges_started_;
  return *e;
}

int Character::next_edge() const {
  const int to = asset_->fat_edges()[static_cast<std::size_t>(edge_)].to_hub;
  if (queued_ >= 0 && asset_->fat_edges()[static_cast<std::size_t>(queued_)].from_hub == to)
    return queued_;
  return default_action_[static_cast<std::size_t>(to)];
}

float Character::reference_rate() const {
  return rate_on_piece(std::min(static_cast<int>(time_), ref_last_ - 1));
}

float Character::rate_on_piece(int r) const {
  // Reference frames per output frame on piece [r, r + 1], where member i's
  // time map has slope sᵢ = dFᵢ/dT (its frames per reference frame).
  const float* maps = asset_->time_maps().data();
  if (options_.timing == BlendTiming::kPaperEq2) {
    // Eq. (2): dT = Σ wᵢ (dT/dFᵢ) dt.
    float rate = 0.0f, slowest = INFINITY;
    for (std::size_t k = 0; k < active_.size(); ++k) {
      const float* map =
          maps + asset_->members()[static_cast<std::size_t>(active_[k])].time_map_first;
      rate += active_weight_[k] / (map[r + 1] - map[r]);
      slowest = std::min(slowest, 1.0f / (map[r + 1] - map[r]));
    }
    // Negative weights could stop or reverse time: keep a tenth of the
    // slowest member's rate.
    return extrapolating_ ? std::max(rate, 0.1f * slowest) : rate;
  }
  // The blend's frames per reference frame are the weighted mean of the
  // members' (BlendTiming::kMemberDurations).
  float frames = 0.0f, shortest = INFINITY;
  for (std::size_t k = 0; k < active_.size(); ++k) {
    const float* map =
        maps + asset_->members()[static_cast<std::size_t>(active_[k])].time_map_first;
    const float s = map[r + 1] - map[r];
    frames += active_weight_[k] * s;
    shortest = std::min(shortest, s);
  }
  // Negative weights could make the mean 0 or less: at least half the
  // shortest member's (convex weights never come near it).
  if (extrapolating_) frames = std::max(frames, 0.5f * shortest);
  return 1.0f / frames;
}

namespace {

struct RootAt {
  float x, z, cos_h, sin_h, heading, height;
};

inline RootAt root_at(const Asset& a, std::int32_t frame, float b) {
  const RootSample& p = a.roots()[static_cast<std::size_t>(frame)];
  const RootSample& q = a.roots()[static_cast<std::size_t>(frame) + 1];
  auto mix = [b](float u, float v) { return u + b * (v - u); };
  return {mix(p.x, q.x),
          mix(p.z, q.z),
          mix(p.cos_heading, q.cos_heading),
          mix(p.sin_heading, q.sin_heading),
          mix(p.heading, q.heading),
          mix(p.height, q.height)};
}

}  // namespace

namespace {

// Member `m`'s root displacement from reference frame t0 to t1, in its own
// heading frame at t0 (x, z), and its heading change.
inline void member_root_delta(const Asset& a, int m, float t0, float t1, int ref_last, float& dx,
                              float& dz, float& dh) {
  std::int32_t f0, f1;
  float b0, b1;
  detail::locate(a, m, t0, ref_last, f0, b0);
  detail::locate(a, m, t1, ref_last, f1, b1);
  const RootAt p = root_at(a, f0, b0);
  const RootAt q = root_at(a, f1, b1);
  const float wx = q.x - p.x, wz = q.z - p.z;
  dx = p.cos_h * wx - p.sin_h * wz;
  dz = p.sin_h * wx + p.cos_h * wz;
  dh = q.heading - p.heading;
}

}  // namespace

void Character::root_delta(float t0, float t1, float& dx, float& dz, float& dh) const {
  // Each member's displacement from t0 to t1 in its own heading frame at t0,
  // blended.
  dx = dz = dh = 0.0f;
  for (std::size_t k = 0; k < active_.size(); ++k) {
    float mx, mz, mh;
    member_root_delta(*asset_, active_[k], t0, t1, ref_last_, mx, mz, mh);
    const float w = active_weight_[k];
    dx += w * mx;
    dz += w * mz;
    dh += w * mh;
  }
}

Vec3 Character::edge_root_landing(int fat_edge, std::span<const float> weights, float* turn) const {
  // Integrated as update() integrates: reference piece by piece, each
  // piece's blended displacement turned by the heading reached so far.
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(fat_edge)];
  const int last = asset_->reference_segment(fat_edge).frame_count - 1;
  float x = 0.0f, z = 0.0f, heading = 0.0f;
  for (int r = 0; r < last; ++r) {
    float dx = 0.0f, dz = 0.0f, dh = 0.0f;
    for (int i = 0; i < e.member_count; ++i) {
      const float w = weights[static_cast<std::size_t>(i)];
      if (w == 0.0f) continue;
      float mx, mz, mh;
      member_root_delta(*asset_, e.first_member + i, static_cast<float>(r),
                        static_cast<float>(r + 1), last, mx, mz, mh);
      dx += w * mx;
      dz += w * mz;
      dh += w * mh;
    }
    const float c = std::cos(heading), s = std::sin(heading);
    x += c * dx + s * dz;
    z += -s * dx + c * dz;
    heading += dh;
  }
  if (turn) *turn = heading;
  return {x, 0.0f, z};
}

void Character::advance_root(float t0, float t1) {
  // The blended displacement turned into the world by the character's heading.
  float dx, dz, dh;
  root_delta(t0, t1, dx, dz, dh);
  const float c = std::cos(heading_), s = std::sin(heading_);
  root_position_.x += c * dx + s * dz;
  root_position_.z += -s * dx + c * dz;
  // Keep the heading in (-pi, pi] so float precision does not drain away on
  // a character that turns for hours.
  heading_ = wrap_angle(heading_ + dh);
}

void Character::blend_pose(float t, const float* start, float* out, float& height, int iterations) {
  height = detail::blend_members(*asset_, active_.data(), active_weight_.data(), active_.size(), t,
                                 ref_last_, start, out, accumulator_.data(), sample_frame_.data(),
                                 sample_fraction_.data(), iterations);
}

void Character::converged_blend(float t, float* out, float& height) {
  // The old edge's pose is a poor seed: where the members differ widely (a
  // kick's foot), 4 power steps from it left HDM05's kicking foot 1.4 rad
  // from the average, which the next frames then caught up with at up to
  // 85 rad/s; and where one member's joint is turned by pi from the rest,
  // it is an eigenvector that power steps never leave. The exact average,
  // in the heaviest member's hemisphere (docs/quality.md, "Converged blends
  // at hubs").
  detail::heaviest_member_pose(*asset_, active_.data(), active_weight_.data(), active_.size(), t,
                               ref_last_, out, accumulator_.data(), sample_frame_.data(),
                               sample_fraction_.data());
  height = detail::average_members(*asset_, active_.data(), active_weight_.data(), active_.size(),
                                   t, ref_last_, out, out, moments_.data(), sample_frame_.data(),
                                   sample_fraction_.data());
}

void Character::bound_offset_steps(float dt) {
  // A frame's shown turn is at most the blend's turn plus the offset's
  // change: where that could pass the members' fastest turn, the offset
  // moves only as far as the blend leaves room for (its velocity stays, so
  // what is held back decays in the following frames).
  const float cap = asset_->rotation_step_max() * dt * static_cast<float>(asset_->fps());
  offset_step_excess(raw_.data(), raw_before_.data(), offset_.data(), offset_before_.data(), cap,
                     step_excess_.data(), stride_);
  for (std::size_t j = 0; j < stride_; ++j) {
    if (step_excess_[j] <= 0.0f) continue;
    const Quat a = soa_get(raw_, stride_, j), b = soa_get(raw_before_, stride_, j);
    const float blend_turn = angle_between(a, b);
    const Vec3 change = get3(offset_, stride_, j) - get3(offset_before_, stride_, j);
    const float moved = length(change), room = std::max(0.0f, cap - blend_turn);
    if (moved <= room) continue;
    set3(offset_, stride_, j, get3(offset_before_, stride_, j) + change * (room / moved));
  }
}

float Character::level_damping(int level) const {
  return 2.0f * 0.69314718f /
         (options_.inertialization_halflife * std::exp2(0.5f * static_cast<float>(level)));
}

void Character::choose_offset_levels() {
  // The spring x(t) = (x + (v + x y) t) e^(-y t) starts with acceleration
  // -(y² x + 2 y v): the least level (the shortest half-life) that keeps it
  // within the bound, the last level where none does.
  const float bound = options_.inertialization_acceleration * asset_->angular_acceleration_p99();
  int legs = 0;
  for (std::size_t j = 0; j < stride_; ++j) {
    const float x = length(get3(offset_, stride_, j)),
                v = length(get3(offset_velocity_, stride_, j));
    int level = 0;
    for (; bound > 0.0f && level + 1 < kOffsetLevels; ++level) {
      const float y = level_damping(level);
      if (y * y * x + 2.0f * y * v <= bound) break;
    }
    offset_level_[j] = static_cast<std::uint8_t>(level);
    if (leg_joint_[j]) legs = std::max(legs, level);
  }
  // One half-life for the root and the legs: their offsets and the
  // anchor's move must decay together, or a planted foot slides.
  slowest_level_ = legs;
  for (std::size_t j = 0; j < stride_; ++j) {
    if (leg_joint_[j]) offset_level_[j] = static_cast<std::uint8_t>(legs);
    slowest_level_ = std::max(slowest_level_, static_cast<int>(offset_level_[j]));
  }
  leg_level_ = legs;
  offset_time_left_ = kOffsetLifeHalflives * options_.inertialization_halflife *
                      std::exp2(0.5f * static_cast<float>(slowest_level_));
}

void Character::decay_offsets(float dt) {
  if (offset_time_left_ <= 0.0f || dt <= 0.0f) return;
  offset_time_left_ -= dt;
  if (offset_time_left_ <= 0.0f) {
    std::fill(offset_.begin(), offset_.end(), 0.0f);
    std::fill(offset_velocity_.begin(), offset_velocity_.end(), 0.0f);
    height_offset_ = height_offset_velocity_ = 0.0f;
    root_position_.x += anchor_left_.x;
    root_position_.z += anchor_left_.z;
    anchor_left_ = anchor_velocity_ = Vec3{};
    return;
  }
  // Critically damped spring towards 0 with half-life h (exact step):
  // y = 2 ln2 / h, x' = e^(-y dt) (x + j dt), v' = e^(-y dt) (v - j y dt),
  // j = v + x y (Holden, "Spring-It-On", 2021).
  float ys[kOffsetLevels], es[kOffsetLevels];
  for (int k = 0; k <= slowest_level_; ++k) {
    ys[k] = level_damping(k);
    es[k] = std::exp(-ys[k] * dt);
  }
  if (slowest_level_ == 0) {  // every joint on the one half-life (most hubs)
    decay_all(offset_.data(), offset_velocity_.data(), offset_.size(), ys[0], dt, es[0]);
  } else {
    for (std::size_t j = 0; j < stride_; ++j) {
      level_y_[j] = ys[offset_level_[j]];
      level_e_[j] = es[offset_level_[j]];
    }
    decay_joints(offset_.data(), offset_velocity_.data(), stride_, level_y_.data(), level_e_.data(),
                 dt);
  }
  // The root's height and the anchor's move go with the legs.
  const float y = ys[leg_level_], e = es[leg_level_];
  const float jh = height_offset_velocity_ + height_offset_ * y;
  height_offset_ = (height_offset_ + jh * dt) * e;
  height_offset_velocity_ = (height_offset_velocity_ - jh * (y * dt)) * e;
  // The root makes the part of the anchor's move the feet's offset gave up.
  const Vec3 ja = anchor_velocity_ + anchor_left_ * y;
  const Vec3 left = (anchor_left_ + ja * dt) * e;
  anchor_velocity_ = (anchor_velocity_ - ja * (y * dt)) * e;
  root_position_.x += anchor_left_.x - left.x;
  root_position_.z += anchor_left_.z - left.z;
  anchor_left_ = left;
}

void Character::follow_control(float dt) {
  const ParameterSpace* space = spaces_[static_cast<std::size_t>(edge_)];
  if (!control_on_ || control_settled_ || !space) return;
  const FatEdge& e = asset_->fat_edges()[static_cast<std::size_t>(edge_)];
  const auto n = static_cast<std::size_t>(e.member_count);
  control_weights(*asset_, *space, control_u_, control_v_,
                  std::span<float>(control_goal_.data(), n));
  // Each weight on the offsets' critically damped spring towards the goal.
  const float y = 2.0f * 0.69314718f / options_.control_halflife;
  const float ex = std::exp(-y * dt);
  float* w = weights_.data() + e.first_member;
  float sum = 0.0f;
  bool settled = true;
  for (std::size_t i = 0; i < n; ++i) {
    const float d = w[i] - control_goal_[i];
    const float j = weight_speed_[i] + d * y;
    float x = control_goal_[i] + (d + j * dt) * ex;
    weight_speed_[i] = (weight_speed_[i] - j * (y * dt)) * ex;
    if (std::fabs(x - control_goal_[i]) < 1e-4f && std::fabs(weight_speed_[i]) < 1e-3f) {
      x = control_goal_[i];
      weight_speed_[i] = 0.0f;
    } else {
      settled = false;
    }
    w[i] = x;  // the goal's own sign: an extrapolated goal has negative weights
    sum += w[i];
  }
  if (sum > 0.0f)
    for (std::size_t i = 0; i < n; ++i) w[i] /= sum;
  control_settled_ = settled;
  rebuild_active();
}

void Character::transition() {
  crossed_hub_ = true;
  const int next = next_edge();
  raise(EventType::kHubReached, edge_, asset_->fat_edges()[static_cast<std::size_t>(edge_)].to_hub);
  if (next == queued_) {
    queued_ = -1;
    Event& action = raise(EventType::kActionStarted, next,
                          asset_->fat_edges()[static_cast<std::size_t>(next)].from_hub);
    action.edge_serial = edges_started_ + 1;  // the serial its edge is about to get
  }
  const bool inertialize = options_.inertialization_halflife > 0.0f;
  if (!inertialize) {
    const EdgeStart started = start_edge(next, true);
    float height = 0.0f;
    converged_blend(0.0f, raw_.data(), height);
    announce_edge(started);
    return;
  }
  // The outgoing edge at its end and half a frame before: the pose and
  // velocity at the hub, with the old offset on them (what the hub shows).
  const float step_s = 0.5f / static_cast<float>(asset_->fps());
  float h_a = 0.0f, h_a0 = 0.0f;
  const float back = std::min(0.5f * reference_rate(), static_cast<float>(ref_last_));
  blend_pose(static_cast<float>(ref_last_), raw_.data(), scratch_a_.data(), h_a, 2);
  const bool anchor = options_.anchor_feet_at_hubs && !feet_.empty();
  if (anchor) blended_contacts(hub_contacts_.data() + feet_.size());  // the old blend's
  blend_pose(static_cast<float>(ref_last_) - back, scratch_a_.data(), scratch_b_.data(), h_a0, 2);
  const bool had_offsets = offset_time_left_ > 0.0f;
  for (std::size_t j = 0; j < rotations_.size(); ++j) {
    const Quat a_end = soa_get(scratch_a_, stride_, j);
    const Vec3 w_a = rotation_vector(a_end * conjugate(soa_get(scratch_b_, stride_, j))) / step_s;
    soa_set(hub_shown_, stride_, j,
            had_offsets ? quat_exp_fast(get3(offset_, stride_, j)) * a_end : a_end);
    set3(hub_velocity_, stride_, j, get3(offset_velocity_, stride_, j) + w_a);
  }
  HubState hub;
  hub.step_s = step_s;
  hub.height = h_a + height_offset_;
  hub.height_velocity = height_offset_velocity_ + (h_a - h_a0) / step_s;
  hub.anchor_velocity = anchor_velocity_;
  if (anchor) {
    // The feet where the hub shows them, and the old blend's foot velocities.
    const std::size_t legs = feet_.size();
    pose_feet(hub_shown_, hub_feet_.data());
    pose_feet(scratch_a_, hub_feet_.data() + 2 * legs);
    pose_feet(scratch_b_, hub_feet_.data() + 3 * legs);
    for (std::size_t l = 0; l < legs; ++l)
      hub_feet_[legs + l] = (hub_feet_[2 * legs + l] - hub_feet_[3 * legs + l]) / step_s;
  }
  offset_time_left_ = kOffsetLifeHalflives * options_.inertialization_halflife;
  const EdgeStart started = start_edge(next, true);
  settle_hub(hub, anchor);
  const Vec3 floor{root_position_.x, 0.0f, root_position_.z};
  if (anchor && started.resolved) {
    // The target was resolved from where the root stands, but the edge's
    // path starts the anchor's move away: resolved again from there, whose
    // weights move the anchor a little, until it stays put.
    auto aim_from = [&](Vec3 move) {
      edge_path_start_ = floor + move;
      target_report_ = resolve_target(edge_, target_, edge_path_start_, edge_start_heading_,
                                      target_has_then_ ? &target_then_ : nullptr);
      apply_control(target_report_.u, target_report_.v);
      rebuild_active();
      settle_hub(hub, anchor);
      return length(anchor_move_by_edge_end() - move);
    };
    // From the second resolution on, halfway to the new anchor: where the
    // weights flip between two anchors, the plain fixed point cycles. The
    // resolution whose anchor moved least is kept.
    Vec3 used = anchor_move_by_edge_end(), best_used = used;
    float best = INFINITY;
    bool last_is_best = false;
    for (int k = 0; k < kAnchorRefinements; ++k) {
      const float miss = aim_from(used);
      last_is_best = miss < best;
      if (last_is_best) {
        best = miss;
        best_used = used;
      }
      if (miss < kAnchorSettled * asset_->height()) break;
      const Vec3 got = anchor_move_by_edge_end();
      used = k == 0 ? got : (used + got) * 0.5f;
    }
    if (!last_is_best) aim_from(best_used);
    // Where the played root will end: the last anchor, not the one aimed with.
    target_report_.expected = target_report_.expected + (anchor_move_by_edge_end() - best_used);
  }
  edge_path_start_ = floor + anchor_move_by_edge_end();
  announce_edge(started);
}

Vec3 Character::anchor_move_by_edge_end() const {
  if (anchor_left_.x == 0.0f && anchor_left_.z == 0.0f && anchor_velocity_.x == 0.0f &&
      anchor_velocity_.z == 0.0f)
    return {};
  // The edge's remaining play time (output seconds), piece by piece.
  float frames = 0.0f;
  for (float t = time_; t < static_cast<float>(ref_last_);) {
    const int r = std::min(static_cast<int>(t), ref_last_ - 1);
    const float next = static_cast<float>(r + 1);
    frames += (next - t) / rate_on_piece(r);
    t = next;
  }
  const float seconds = frames / static_cast<float>(asset_->fps());
  // What the spring (decay_offsets()) still holds then; nothing once the
  // offsets' life is over.
  if (seconds >= offset_time_left_) return anchor_left_;
  const float y = level_damping(leg_level_);
  const Vec3 held =
      (anchor_left_ + (anchor_velocity_ + anchor_left_ * y) * seconds) * std::exp(-y * seconds);
  return anchor_left_ - held;
}

void Character::settle_hub(const HubState& hub, bool anchor) {
  // The incoming edge at its start and half a frame after: its pose and
  // velocity at the hub, which the offsets take the hub's shown ones to.
  float h_b = 0.0f, h_b1 = 0.0f;
  converged_blend(0.0f, raw_.data(), h_b);
  if (anchor) blended_contacts(hub_contacts_.data());
  const float ahead = std::min(0.5f * reference_rate(), static_cast<float>(ref_last_));
  blend_pose(ahead, raw_.data(), scratch_c_.data(), h_b1, 2);
  for (std::size_t j = 0; j < rotations_.size(); ++j) {
    const Quat b_start = soa_get(raw_, stride_, j);
    const Vec3 w_b =
        rotation_vector(soa_get(scratch_c_, stride_, j) * conjugate(b_start)) / hub.step_s;
    set3(offset_, stride_, j,
         rotation_vector(soa_get(hub_shown_, stride_, j) * conjugate(b_start)));
    set3(offset_velocity_, stride_, j, get3(hub_velocity_, stride_, j) - w_b);
  }
  height_offset_ = hub.height - h_b;
  height_offset_velocity_ = hub.height_velocity - (h_b1 - h_b) / hub.step_s;
  choose_offset_levels();
  if (!anchor) return;
  // The move that keeps the planted feet where the hub shows them: each
  // leg's difference between the shown foot and the new blend's, weighted
  // by the lesser of its contact labels in the two blends (averaged where
  // two feet stand); its velocity is the two blends' foot velocities'
  // difference, which the offsets carry. A foot the old blend still swings
  // and the new one plants (the sneaking's hubs, 30 cm apart) is not
  // anchored: holding it would glide the whole body back instead.
  const std::size_t legs = feet_.size();
  const Vec3* shown = hub_feet_.data();
  const Vec3* shown_velocity = shown + legs;
  Vec3* start = hub_feet_.data() + 2 * legs;
  Vec3* after = start + legs;
  pose_feet(raw_, start);
  pose_feet(scratch_c_, after);
  Vec3 d{}, v{};
  float weight = 0.0f;
  for (std::size_t l = 0; l < legs; ++l) {
    const float c = std::clamp(std::min(hub_contacts_[l], hub_contacts_[legs + l]), 0.0f, 1.0f);
    d = d + (shown[l] - start[l]) * c;
    // Two blends' standing feet differ in velocity by their roots' speeds;
    // a larger difference is a foot labelled planted that moves (a hub
    // while it rolls off), whose velocity the root must not take over.
    const Vec3 dv = shown_velocity[l] - (after[l] - start[l]) / hub.step_s;
    if (length(dv) <= kStandingFootSpeed * asset_->height()) v = v + dv * c;
    weight += c;
  }
  const float share = 1.0f / std::max(weight, 1.0f);
  // The old anchor's remaining move is in the shown feet already (the new
  // offsets take over the old ones): the root owes only the new one, and
  // carries on the old one's velocity as the offsets carry theirs.
  anchor_left_ = Vec3{d.x * share, 0.0f, d.z * share};
  anchor_velocity_ = hub.anchor_velocity + Vec3{v.x * share, 0.0f, v.z * share};
}

void Character::update(float dt) {
  if (!(dt > 0.0f)) dt = 0.0f;  // also NaN
  dt = std::min(dt, kMaxUpdateSeconds);
  clock_ += dt;
  const Vec3 floor_before{root_position_.x, 0.0f, root_position_.z};
  const float heading_before = heading_;
  if (!events_from_create_) event_count_ = events_dropped_ = 0;
  events_from_create_ = first_frame_;  // create()'s own update(0) keeps them
  event_time_ = 0.0f;
  const float fps = static_cast<float>(asset_->fps());
  float frames_left = dt * fps;
  // Every member's time map is linear between reference frames, so Eq. (2)
  // has a constant rate on each piece [r, r + 1]: integrate it exactly,
  // piece by piece (a lone member then plays exactly at its own rate).
  if (dt > 0.0f) follow_control(dt);
  const bool had_offsets = offset_time_left_ > 0.0f && options_.offset_steps_within_members;
  if (had_offsets) {
    std::copy(raw_.begin(), raw_.end(), raw_before_.begin());
    std::copy(offset_.begin(), offset_.end(), offset_before_.begin());
  }
  crossed_hub_ = false;
  for (int pieces = 0; frames_left > 0.0f && pieces < kMaxPiecesPerUpdate;) {
    float used = 0.0f;
    while (frames_left > 0.0f && time_ < static_cast<float>(ref_last_) &&
           pieces < kMaxPiecesPerUpdate) {
      ++pieces;
      const int r = std::min(static_cast<int>(time_), ref_last_ - 1);
      const float rate = rate_on_piece(r);
      const float piece_end = static_cast<float>(r + 1);
      const float need = (piece_end - time_) / rate;
      const float t0 = time_;
      if (frames_left < need) {
        time_ = std::min(time_ + rate * frames_left, piece_end);
        used += frames_left;
        frames_left = 0.0f;
      } else {
        time_ = piece_end;
        frames_left -= need;
        used += need;
      }
      // The root moves piece by piece, as predicted_edge_end() and the
      // target resolution integrate it, so predictions are what plays.
      advance_root(t0, time_);
    }
    decay_offsets(used / fps);
    if (time_ >= static_cast<float>(ref_last_)) {
      event_time_ = dt - frames_left / fps;
      transition();
      edge_start_clock_ = clock_ - static_cast<double>(frames_left / fps);
    }
  }
  const int iterations = first_frame_ ? 4 : options_.blend_iterations;
  first_frame_ = false;
  blend_pose(time_, raw_.data(), raw_.data(), height_, iterations);
  const bool offsets = offset_time_left_ > 0.0f;
  if (offsets && had_offsets && !crossed_hub_ && dt > 0.0f) bound_offset_steps(dt);
  const std::vector<float>& shown = offsets ? shown_ : raw_;
  if (offsets) apply_offsets(raw_.data(), offset_.data(), shown_.data(), stride_);
  for (std::size_t j = 0; j < rotations_.size(); ++j) {
    rotations_[j] = soa_get(shown, stride_, j);
    // Offsets of a radian or more (a hub far from its matches) are past the
    // polynomial's range: the exact exp.
    if (offsets && dot(get3(offset_, stride_, j), get3(offset_, stride_, j)) >= 1.0f)
      rotations_[j] = quat_exp_fast(get3(offset_, stride_, j)) * soa_get(raw_, stride_, j);
  }
  rotations_[0] = yaw_rotation(heading_) * rotations_[0];
  root_position_.y = height_ + (offsets ? height_offset_ : 0.0f);
  lock_feet(dt);

  // Root motion in the frame the update started in; the yaw is the wrapped
  // difference (one update turns far less than half a turn).
  const float wx = root_position_.x - floor_before.x, wz = root_position_.z - floor_before.z;
  const float c = std::cos(heading_before), s = std::sin(heading_before);
  root_motion_.translation = {c * wx - s * wz, 0.0f, s * wx + c * wz};
  root_motion_.yaw = wrap_angle(heading_ - heading_before);
}

Status Character::set_root(Vec3 floor_position, float heading) {
  if (!is_finite(floor_position) || !std::isfinite(heading))
    return Error{"", 0, "the root's new position and heading must be finite",
                 ErrorCode::kInvalidArgument};
  // The rigid floor motion taking the old placement to the new one:
  // world' = R(turn) (world - old) + new.
  // The new heading reduced first: heading - heading_ in float would lose
  // heading_ (and the turn) next to a huge heading.
  const float target = wrap_angle(heading);
  const float turn = wrap_angle(target - heading_);
  const Quat yaw = yaw_rotation(turn);
  const Vec3 from{root_position_.x, 0.0f, root_position_.z};
  const Vec3 to{floor_position.x, 0.0f, floor_position.z};
  const auto place = [&](Vec3 p) { return rotate(yaw, p - from) + to; };
  for (Foot& foot : feet_) {
    foot.lock = place(foot.lock);
    foot.last = place(foot.last);
    foot.offset = rotate(yaw, foot.offset);
    foot.offset_velocity = rotate(yaw, foot.offset_velocity);
  }
  anchor_left_ = rotate(yaw, anchor_left_);
  anchor_velocity_ = rotate(yaw, anchor_velocity_);
  edge_start_position_ = place(edge_start_position_);
  edge_path_start_ = place(edge_path_start_);
  edge_start_heading_ = wrap_angle(edge_start_heading_ + turn);
  target_report_.expected = place(target_report_.expected);
  root_position_ = {to.x, root_position_.y, to.z};
  heading_ = target;
  rotations_[0] = yaw * rotations_[0];
  return Ok{};
}

void Character::leg_globals() {
  const Skeleton& s = asset_->skeleton();
  for (std::int32_t j : ik_joints_) {
    const auto u = static_cast<std::size_t>(j);
    globals_[u] = j == 0 ? Transform{rotations_[0], root_position_}
                         : detail::compose(globals_[static_cast<std::size_t>(s.parents[u])],
                                           rotations_[u], s.offsets[u]);
  }
}

void Character::blended_contacts(float* out) const {
  const Asset& a = *asset_;
  const std::size_t legs = feet_.size();
  for (std::size_t l = 0; l < legs; ++l) {
    float c = 0.0f;
    for (std::size_t k = 0; k < active_.size(); ++k) {
      const std::size_t f = static_cast<std::size_t>(sample_frame_[k]) * legs + l;
      const float c0 = a.contacts()[f], c1 = a.contacts()[f + legs];
      c += active_weight_[k] * (c0 + sample_fraction_[k] * (c1 - c0));
    }
    out[l] = c;
  }
}

void Character::pose_feet(const std::vector<float>& pose, Vec3* out) {
  // rotations_ and globals_ are scratch here: update() sets both afresh
  // after the transition that calls this.
  for (std::int32_t j : ik_joints_) {
    const auto u = static_cast<std::size_t>(j);
    rotations_[u] = soa_get(pose, stride_, u);
  }
  rotations_[0] = yaw_rotation(heading_) * rotations_[0];
  leg_globals();
  for (std::size_t l = 0; l < feet_.size(); ++l) {
    const Vec3 p = globals_[static_cast<std::size_t>(asset_->legs()[l].contact)].translation;
    out[l] = Vec3{p.x, 0.0f, p.z};
  }
}

void Character::set_foot_locking(bool on) { options_.foot_locking = on; }

void Character::lock_feet(float dt) {
  if (feet_.empty()) return;
  // Switched off: feet still held or springing back are released and
  // settle as usual; once all are the blend's, nothing more runs.
  if (!options_.foot_locking) {
    bool settled = true;
    for (const Foot& f : feet_)
      settled =
          settled && !f.planted && f.offset.x == 0.0f && f.offset.y == 0.0f && f.offset.z == 0.0f;
    if (settled) {
      for (Foot& f : feet_) {
        f.seen = false;  // switched on again: start afresh
        f.contact = 0.0f;
      }
      return;
    }
  }
  const Asset& a = *asset_;
  const std::size_t legs = feet_.size();
  // The blended labels, from the frames blend_pose() just sampled.
  blended_contacts(hub_contacts_.data());
  for (std::size_t l = 0; l < legs; ++l) feet_[l].contact = hub_contacts_[l];
  leg_globals();
  const float unlock = options_.foot_unlock_distance * a.height();
  // Two springs: the release's, and the touch-down glide's.
  const float y_free = 2.0f * 0.69314718f / options_.foot_release_halflife;
  const float y_plant = 2.0f * 0.69314718f / options_.foot_plant_halflife;
  const float e_free = std::exp(-y_free * dt), e_plant = std::exp(-y_plant * dt);
  for (std::size_t l = 0; l < legs; ++l) {
    Foot& foot = feet_[l];
    const Leg& leg = a.legs()[l];
    const Vec3 blend = globals_[static_cast<std::size_t>(leg.contact)].translation;
    const bool wants = options_.foot_locking && foot.contact >= 0.5f;
    if (!wants) foot.armed = true;
    if (!foot.seen) {
      // The first pose: planted where the blend puts the foot.
      foot.seen = true;
      foot.planted = wants;
      foot.lock = foot.last = blend;
      foot.last_knee = -1.0f;  // unknown: no bound on the next frame's knee
      continue;
    }
    const Vec3 velocity = dt > 0.0f ? (blend - foot.last) / dt : Vec3{};
    foot.last = blend;
    // A foot the blend moves along the floor faster than a touch-down's
    // glide can absorb is not standing, whatever its label says (a hub
    // between a swing's end and a stance's start labels a foot planted
    // while the inertialized pose still carries it forward): holding it
    // would bend the knee against the blend until the lock tears.
    const float floor_speed = std::hypot(velocity.x, velocity.z);
    const bool sliding = floor_speed > kMostGlide * a.height() * y_plant;
    // The offset decays on a critically damped spring (exact step, as
    // decay_offsets()): the glide's while planted, the release's while free.
    const float y = foot.planted ? y_plant : y_free;
    const float e = foot.planted ? e_plant : e_free;
    const Vec3 j = foot.offset_velocity + foot.offset * y;
    foot.offset = (foot.offset + j * dt) * e;
    foot.offset_velocity = (foot.offset_velocity - j * (y * dt)) * e;
    if (!foot.planted && !foot.armed && length(foot.offset) < kRearmShare * unlock)
      foot.armed = true;
    if (foot.planted) {
      // A lock holds the foot along the floor only; its height is the
      // blend's. A foot that plants while still coming down (a hub that
      // joins a swing's end to a stance's start) then lands where the
      // blend lands it, instead of being held in the air and torn.
      foot.lock.y = blend.y;
      const bool stretched = length(blend - foot.lock) > unlock;
      if (!wants || stretched || sliding) {
        // Let go from where the foot is shown, at its velocity: the offset
        // starts at the shown point and cancels the blend's velocity. A
        // foot torn from its lock waits until its release brings it back
        // near the blend (kRearmShare): re-locking at once would lock and
        // tear every frame where the blend drags a planted foot along.
        foot.planted = false;
        foot.armed = !stretched && !sliding;
        foot.offset = foot.lock + foot.offset - blend;
        foot.offset_velocity = foot.offset_velocity - velocity;
      }
    } else if (wants && foot.armed && !sliding) {
      // Touch down without a jump in position or velocity: the shown foot
      // (blend + offset) glides on from its velocity and comes to rest
      // exponentially at the lock, which lies that glide ahead: with
      // offset x = -v / y and velocity v, the spring gives x(t) = x e^(-y t)
      // (no overshoot, so no slide back). The glide is capped so that a
      // foot landing fast is not carried far.
      // Along the floor only (the lock holds no height).
      const Vec3 shown_velocity = velocity + foot.offset_velocity;
      Vec3 glide{shown_velocity.x / y_plant, 0.0f, shown_velocity.z / y_plant};
      const float most = kMostGlide * a.height();
      if (length(glide) > most) glide = glide * (most / length(glide));
      // The height keeps its release offset and velocity (see above).
      foot.planted = true;
      foot.lock =
          Vec3{blend.x + foot.offset.x + glide.x, blend.y, blend.z + foot.offset.z + glide.z};
      foot.offset = Vec3{-glide.x, foot.offset.y, -glide.z};
      foot.offset_velocity = Vec3{glide.x * y_plant, foot.offset_velocity.y, glide.z * y_plant};
    }
    // Planted, the foot is the lock plus the decaying glide (the offset then
    // counts from the lock); free, the blend plus the release offset.
    const Vec3 shown = foot.planted ? foot.lock + foot.offset : blend + foot.offset;
    // The IK moves the knee away from the blend's angle, and back to it, at
    // most foot_knee_rate: a released foot's spring catching up with a
    // blend that already bends the knee fast would otherwise add its own
    // turn to the blend's.
    const float most_turn = options_.foot_knee_rate * dt;
    const auto hip = static_cast<std::size_t>(leg.hip), knee = static_cast<std::size_t>(leg.knee),
               ankle = static_cast<std::size_t>(leg.ankle);
    const TwoBoneChain chain{globals_[hip].translation, globals_[knee].translation,
                             globals_[ankle].translation};
    const Vec3 up_bone = chain.hip - chain.knee, down_bone = chain.ankle - chain.knee;
    const float blend_knee = std::acos(
        std::clamp(dot(up_bone, down_bone) / std::max(1e-12f, length(up_bone) * length(down_bone)),
                   -1.0f, 1.0f));
    // Nor does the shown knee turn faster than the blend's own or
    // foot_knee_rate, whichever is more: where the blend already bends the
    // knee fast, the IK's turn may shrink but not add to it (the sneaking's
    // knee stepped 0.190 rad a frame where its blend's stepped 0.168).
    const bool known = foot.last_knee >= 0.0f;
    const float step =
        known ? std::max(std::fabs(blend_knee - foot.last_blend_knee), most_turn) : INFINITY;
    const bool knee_free = std::fabs(foot.knee_correction) <= most_turn &&
                           (!known || std::fabs(blend_knee - foot.last_knee) <= step);
    // The knee the blend alone shows, remembered for the next frame's bound.
    auto as_blend = [&] {
      foot.knee_correction = 0.0f;
      foot.last_knee = foot.last_blend_knee = blend_knee;
    };
    // A released foot back on the blend within a millimetre (and slow), its
    // knee too, is the blend's again: no IK until its next touch-down.
    if (!foot.planted && knee_free && length(foot.offset) < kSettled * a.height() &&
        length(foot.offset_velocity) < kSettled * a.height() * y_free) {
      foot.offset = foot.offset_velocity = Vec3{};
      as_blend();
      continue;
    }
    const Vec3 move = shown - blend;
    if (dot(move, move) < 1e-10f && knee_free) {
      as_blend();
      continue;
    }
    const Quat knee_world = globals_[knee].rotation;
    float low = blend_knee + foot.knee_correction - most_turn,
          high = blend_knee + foot.knee_correction + most_turn;
    if (known) {
      low = std::max(low, foot.last_knee - step);
      high = std::min(high, foot.last_knee + step);
      if (low > high) low = high = 0.5f * (low + high);
    }
    const KneeRange range{low, high};
    const TwoBoneSolution ik =
        solve_two_bone_ik(chain, chain.ankle + move, detail::rotated(knee_world, leg.hinge), range);
    foot.knee_correction = ik.knee_angle - blend_knee;
    foot.last_knee = ik.knee_angle;
    foot.last_blend_knee = blend_knee;
    // World turns into local ones: a joint turned by D in the world with its
    // parent fixed has local' = local * G^-1 D G (G its world rotation); the
    // ankle, whose parents turn by hip * knee, undoes that to keep its world
    // rotation.
    const Quat hip_world = globals_[hip].rotation, ankle_world = globals_[ankle].rotation;
    auto turned = [](Quat local, Quat world, Quat d) {
      return detail::normalized(local * (conjugate(world) * d * world));
    };
    rotations_[hip] = turned(rotations_[hip], hip_world, ik.hip);
    rotations_[knee] = turned(rotations_[knee], knee_world, ik.knee);
    rotations_[ankle] = turned(rotations_[ankle], ankle_world, conjugate(ik.hip * ik.knee));
    // A later leg hanging below this one's hip (a strange rig: legs found
    // offline never share one) needs the chain again.
    if (foot.moves_later_leg) leg_globals();
  }
}

void Character::pose(std::span<Quat> rotations, Vec3& root_position) const {
  std::copy(rotations_.begin(), rotations_.end(), rotations.begin());
  root_position = root_position_;
}

std::span<const Transform> Character::forward_kinematics() {
  forward_kinematics(globals_);
  return globals_;
}

void Character::forward_kinematics(std::span<Transform> out) const {
  const ForwardKinematicsJob job{
      .asset = asset_, .rotations = rotations_, .root_position = root_position_, .out = out};
  const Status done = job.run();
  FG_ASSERT(done.ok(), "Character::forward_kinematics: `out` holds joint_count transforms");
  (void)done;
}

}  // namespace fg::rt
