#include "play_model.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/offline/random.h"
#include "fatgraph/runtime/parameter_space.h"

namespace fg::viewer {

namespace {

float uniform(std::uint64_t& s, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(fg::uniform(s));
}

}  // namespace

float apply_dead_zone(float value) {
  const float a = std::fabs(value);
  if (!(a > kStickDeadZone)) return 0.0f;
  return std::copysign(std::min(1.0f, (a - kStickDeadZone) / (1.0f - kStickDeadZone)), value);
}

PlayModel::PlayModel(const rt::Asset& asset, Vec3 start_position, float start_heading)
    : asset_(&asset) {
  rt::CharacterOptions options;
  options.start_position = start_position;
  options.start_heading = start_heading;
  auto c = rt::Character::create(asset, options);
  if (!c) c = rt::Character::create(asset);  // a start that is not finite: the origin
  character_ = std::make_unique<rt::Character>(std::move(*c));  // the asset is valid
  played_.push_back(character_->fat_edge());
  seen_ = character_->edges_started();
  last_heading_ = character_->heading();
  apply_control();
}

void PlayModel::apply_control() {
  (void)character_->set_control(u_, v_);  // finite by construction
}

void PlayModel::set_stick(float x, float y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  u_ = apply_dead_zone(x);
  v_ = apply_dead_zone(y);
  apply_control();
}

void PlayModel::hold_keys(float dx, float dy, float dt) {
  if (dx == 0.0f && dy == 0.0f) return;
  u_ = std::clamp(u_ + dx * kKeyControlSpeed * dt, -1.0f, 1.0f);
  v_ = std::clamp(v_ + dy * kKeyControlSpeed * dt, -1.0f, 1.0f);
  apply_control();
}

void PlayModel::set_pad(float u, float v) {
  if (!std::isfinite(u) || !std::isfinite(v)) return;
  u_ = std::clamp(u, -1.0f, 1.0f);
  v_ = std::clamp(v, -1.0f, 1.0f);
  apply_control();
}

std::vector<ActionSlot> PlayModel::action_slots() const {
  const rt::FatEdge& now = asset_->fat_edges()[static_cast<std::size_t>(character_->fat_edge())];
  std::vector<ActionSlot> slots;
  for (std::int32_t e : asset_->hubs()[static_cast<std::size_t>(now.to_hub)].out_edges) {
    const rt::FatEdge& fe = asset_->fat_edges()[static_cast<std::size_t>(e)];
    ActionSlot s;
    s.fat_edge = e;
    s.label = std::to_string(slots.size() + 1) + ": " +
              (fe.name.empty() ? "edge " + std::to_string(e) : fe.name) + " (" +
              std::to_string(fe.member_count) + ")";
    slots.push_back(std::move(s));
  }
  return slots;
}

bool PlayModel::press_action(int slot) {
  const std::vector<ActionSlot> slots = action_slots();
  if (slot < 0 || slot >= static_cast<int>(slots.size())) return false;
  return static_cast<bool>(
      character_->queue_action(slots[static_cast<std::size_t>(slot)].fat_edge));
}

bool PlayModel::click(const Ray& ray) {
  // The edge that will start next, and the frame it will start in.
  const rt::FatEdge& now = asset_->fat_edges()[static_cast<std::size_t>(character_->fat_edge())];
  int next = character_->queued_action();
  if (next < 0 || asset_->fat_edges()[static_cast<std::size_t>(next)].from_hub != now.to_hub)
    next = asset_->hubs()[static_cast<std::size_t>(now.to_hub)].out_edges[0];
  const rt::ParameterSpace* space = rt::find_parameter_space(*asset_, next);
  if (!space) return false;
  Vec3 start;
  float heading;
  character_->predicted_edge_end(start, heading);
  const float c = std::cos(heading), s = std::sin(heading);
  auto to_world = [&](Vec3 l) { return start + Vec3{c * l.x + s * l.z, l.y, -s * l.x + c * l.z}; };
  const Vec3 origin = to_world(space->origin);
  const Vec3 normal = to_world(space->normal) - start;
  Vec3 hit;
  if (std::fabs(normal.y) > 0.7f) {
    // A flat space (steps): the ground point, at the plane's height.
    if (!intersect_plane(ray, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, hit)) return false;
    hit.y = origin.y;
  } else if (!intersect_plane(ray, origin, normal, hit)) {
    return false;
  }
  auto r = character_->set_target(hit);
  if (!r) return false;
  has_target_ = true;
  target_ = hit;
  report_ = *r;
  return true;
}

void PlayModel::set_crowd(int count, std::uint64_t seed) {
  crowd_.reset();
  crowd_clock_.clear();
  if (count <= 0) return;
  crowd_rng_ = seed;
  std::vector<rt::Character> members;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  for (int i = 0; i < count; ++i) {
    rt::CharacterOptions o;
    o.start_position = {2.5f * static_cast<float>(i % side - side / 2) + 3.0f, 0.0f,
                        2.5f * static_cast<float>(i / side - side / 2) + 3.0f};
    o.start_heading = uniform(crowd_rng_, -3.14159f, 3.14159f);
    auto c = rt::Character::create(*asset_, o);
    (void)c->set_control(uniform(crowd_rng_, -1, 1), uniform(crowd_rng_, -1, 1));
    members.push_back(std::move(*c));
    crowd_clock_.push_back(uniform(crowd_rng_, 0.0f, 3.0f));
  }
  crowd_ = std::make_unique<rt::Crowd>(std::move(members), 0);
}

void PlayModel::update(float dt) {
  character_->update(dt);
  float d = character_->heading() - last_heading_;
  if (d > 3.14159265f) d -= 6.2831853f;
  if (d < -3.14159265f) d += 6.2831853f;
  turn_ += d;
  last_heading_ = character_->heading();
  if (character_->edges_started() != seen_) {
    seen_ = character_->edges_started();
    played_.push_back(character_->fat_edge());
    if (has_target_ && character_->target_report().resolved &&
        character_->target_report().edge_serial == seen_)
      report_ = character_->target_report();
    else if (has_target_ && !character_->has_pending_target() &&
             character_->target_report().edge_serial + 1 < seen_)
      has_target_ = false;  // reached: the next step starts without one
  }
  if (crowd_) {
    auto chars = crowd_->characters();
    for (std::size_t i = 0; i < chars.size(); ++i) {
      crowd_clock_[i] -= dt;
      if (crowd_clock_[i] <= 0.0f) {
        crowd_clock_[i] = uniform(crowd_rng_, 2.0f, 5.0f);
        (void)chars[i].set_control(uniform(crowd_rng_, -1, 1), uniform(crowd_rng_, -0.5f, 1));
      }
    }
    crowd_->update(dt, true);
  }
}

}  // namespace fg::viewer
