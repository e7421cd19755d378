// Play mode without the drawing: one steered character (or a crowd) on a
// compiled asset, the input mapping (stick, keys, parameter pad, action
// keys, clicks), and what the viewer reports. The viewer's window feeds it
// and draws it; tests drive it directly.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/runtime/character.h"
#include "fatgraph/runtime/crowd.h"
#include "view_math.h"

namespace fg::viewer {

// Stick values below this (per axis magnitude) read as 0; the rest is
// rescaled to keep the full range.
inline constexpr float kStickDeadZone = 0.15f;
float apply_dead_zone(float value);

// Keyboard control speed: the control point moves this much per second
// while an arrow or WASD key is held.
inline constexpr float kKeyControlSpeed = 1.5f;

struct ActionSlot {
  int fat_edge = 0;
  std::string label;  // "1: walk (28 members)"
};

class PlayModel {
 public:
  // The character starts at hub 0's default edge, at `start_position` (on
  // the floor) facing `start_heading` (radians about +Y). `asset` must
  // outlive the model.
  explicit PlayModel(const rt::Asset& asset, Vec3 start_position = {}, float start_heading = 0.0f);

  const rt::Asset& asset() const { return *asset_; }
  rt::Character& character() { return *character_; }
  const rt::Character& character() const { return *character_; }

  // Control (u, v) in [-1, 1]^2, from whichever device moved last.
  void set_stick(float x, float y);              // gamepad or script; dead zone applied
  void hold_keys(float dx, float dy, float dt);  // -1, 0, 1 per axis: move smoothly
  void set_pad(float u, float v);                // the on-screen parameter pad (mouse)
  void center_control() { set_pad(0.0f, 0.0f); }
  float control_u() const { return u_; }
  float control_v() const { return v_; }

  // The fat edges leaving the hub the current edge leads to, in key order
  // (keys 1-9, gamepad A, B, X, Y for the first four).
  std::vector<ActionSlot> action_slots() const;
  // Queues the action in slot `slot`; false when there is none.
  bool press_action(int slot);

  // A click: the ray meets the ground (for an edge whose space is flat: a
  // step target, lifted to the plane's height) or the next edge's plane in
  // front of the character (a kick or a swing); that point becomes the
  // next edge's target. False when the next edge has no parameter space or
  // the ray misses.
  bool click(const Ray& ray);
  bool has_target() const { return has_target_; }
  Vec3 target() const { return target_; }
  const rt::TargetReport& target_report() const { return report_; }

  // Crowd: `count` more characters (0 removes them) with random controls
  // changed every few seconds, on all cores.
  void set_crowd(int count, std::uint64_t seed = 1);
  int crowd_size() const { return crowd_ ? static_cast<int>(crowd_->characters().size()) : 0; }
  const rt::Crowd* crowd() const { return crowd_.get(); }

  void update(float dt);

  // The heading's change since the start, unwrapped (radians, + = left).
  float total_turn() const { return turn_; }
  // Fat edges started, in order (the first included).
  const std::vector<int>& played() const { return played_; }

 private:
  void apply_control();

  const rt::Asset* asset_;
  std::unique_ptr<rt::Character> character_;
  std::unique_ptr<rt::Crowd> crowd_;
  std::vector<float> crowd_clock_;
  std::uint64_t crowd_rng_ = 1;
  float u_ = 0.0f, v_ = 0.0f;
  bool has_target_ = false;
  Vec3 target_{};
  rt::TargetReport report_;
  std::vector<int> played_;
  float turn_ = 0.0f, last_heading_ = 0.0f;
  std::uint64_t seen_ = 0;
};

}  // namespace fg::viewer
