// Column-major 4x4 matrices for the viewer's camera and drawing (OpenGL's
// convention), and the ray through a pixel. Plain structs, no GL.
#pragma once

#include <array>
#include <cmath>

#include "fatgraph/core/quat.h"
#include "fatgraph/core/vec3.h"

namespace fg::viewer {

struct Mat4 {
  std::array<float, 16> m{};  // m[column * 4 + row]
  static Mat4 identity() {
    Mat4 r;
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0f;
    return r;
  }
  float& at(int row, int col) { return m[static_cast<std::size_t>(col * 4 + row)]; }
  float at(int row, int col) const { return m[static_cast<std::size_t>(col * 4 + row)]; }
};

inline Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0.0f;
      for (int k = 0; k < 4; ++k) s += a.at(row, k) * b.at(k, c);
      r.at(row, c) = s;
    }
  return r;
}

// Perspective projection: vertical field of view (radians), aspect w/h.
Mat4 perspective(float fov_y, float aspect, float near, float far);
// View matrix of an eye looking at `target` with +Y up.
Mat4 look_at(Vec3 eye, Vec3 target, Vec3 up = {0.0f, 1.0f, 0.0f});
// Model matrix of a unit shape scaled by `scale`, rotated by `q`, moved to `t`.
Mat4 transform(Vec3 t, Quat q, Vec3 scale);
// The rotation taking +Y onto the unit vector `d`.
Quat rotation_from_y(Vec3 d);

// `projection` followed by a shift of the image by `ndc_dx` (in normalised
// device coordinates: 1 = half the view's width), to keep the scene clear of
// a wide panel.
Mat4 shift_image(const Mat4& projection, float ndc_dx);

struct Ray {
  Vec3 origin{}, direction{};  // direction unit
};
// The ray from an eye through pixel (x, y) (from the top-left) of a
// `width` x `height` view, for the camera's view and projection.
Ray pixel_ray(const Mat4& view, const Mat4& projection, float x, float y, float width,
              float height);
// Where the ray meets the plane through `point` with normal `n`; false when
// it runs parallel to it or meets it behind its origin.
bool intersect_plane(const Ray& ray, Vec3 point, Vec3 n, Vec3& hit);

}  // namespace fg::viewer
