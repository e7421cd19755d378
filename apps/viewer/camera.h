// The follow camera: orbits a point that chases the character, with yaw,
// pitch and distance the mouse changes. No GL.
#pragma once

#include <cmath>

#include "view_math.h"

namespace fg::viewer {

struct OrbitCamera {
  Vec3 target{0.0f, 1.0f, 0.0f};
  float yaw = 0.6f;     // radians about +Y, 0 looks along -Z... from +Z
  float pitch = 0.35f;  // radians above the horizon
  float distance = 5.0f;
  float fov_y = 0.9f;

  // Moves the target towards `point` (half the way in `halflife` seconds).
  void follow(Vec3 point, float dt, float halflife = 0.25f) {
    const float k = 1.0f - std::exp2(-dt / halflife);
    target = target + (point - target) * k;
  }
  void orbit(float dx, float dy) {
    yaw -= dx;
    pitch = std::fmin(1.45f, std::fmax(-0.2f, pitch + dy));
  }
  void zoom(float steps) {
    distance = std::fmin(200.0f, std::fmax(0.8f, distance * std::pow(0.9f, steps)));
  }
  Vec3 eye() const {
    return target +
           Vec3{std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch)} *
               distance;
  }
  Mat4 view() const { return look_at(eye(), target); }
  Mat4 projection(float aspect) const { return perspective(fov_y, aspect, 0.05f, 500.0f); }
};

}  // namespace fg::viewer
