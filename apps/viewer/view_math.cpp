#include "view_math.h"

namespace fg::viewer {

Mat4 perspective(float fov_y, float aspect, float near, float far) {
  const float f = 1.0f / std::tan(0.5f * fov_y);
  Mat4 r;
  r.at(0, 0) = f / aspect;
  r.at(1, 1) = f;
  r.at(2, 2) = (far + near) / (near - far);
  r.at(2, 3) = 2.0f * far * near / (near - far);
  r.at(3, 2) = -1.0f;
  return r;
}

Mat4 look_at(Vec3 eye, Vec3 target, Vec3 up) {
  const Vec3 f = normalize(target - eye);
  const Vec3 s = normalize(cross(f, up));
  const Vec3 u = cross(s, f);
  Mat4 r = Mat4::identity();
  r.at(0, 0) = s.x;
  r.at(0, 1) = s.y;
  r.at(0, 2) = s.z;
  r.at(1, 0) = u.x;
  r.at(1, 1) = u.y;
  r.at(1, 2) = u.z;
  r.at(2, 0) = -f.x;
  r.at(2, 1) = -f.y;
  r.at(2, 2) = -f.z;
  r.at(0, 3) = -dot(s, eye);
  r.at(1, 3) = -dot(u, eye);
  r.at(2, 3) = dot(f, eye);
  return r;
}

Mat4 transform(Vec3 t, Quat q, Vec3 scale) {
  const Vec3 x = rotate(q, Vec3{1, 0, 0}) * scale.x;
  const Vec3 y = rotate(q, Vec3{0, 1, 0}) * scale.y;
  const Vec3 z = rotate(q, Vec3{0, 0, 1}) * scale.z;
  Mat4 r = Mat4::identity();
  r.at(0, 0) = x.x;
  r.at(1, 0) = x.y;
  r.at(2, 0) = x.z;
  r.at(0, 1) = y.x;
  r.at(1, 1) = y.y;
  r.at(2, 1) = y.z;
  r.at(0, 2) = z.x;
  r.at(1, 2) = z.y;
  r.at(2, 2) = z.z;
  r.at(0, 3) = t.x;
  r.at(1, 3) = t.y;
  r.at(2, 3) = t.z;
  return r;
}

Quat rotation_from_y(Vec3 d) {
  // Half-way quaternion between +Y and d; +Y to -Y turns about X.
  const Vec3 y{0.0f, 1.0f, 0.0f};
  const float c = dot(y, d);
  if (c < -0.9999f) return {0.0f, 1.0f, 0.0f, 0.0f};
  const Vec3 a = cross(y, d);
  return normalize(Quat{1.0f + c, a.x, a.y, a.z});
}

namespace {

// Inverse of a general 4x4 (cofactors), enough for a view-projection.
Mat4 inverse(const Mat4& a) {
  const auto& m = a.m;
  Mat4 r;
  auto& inv = r.m;
  inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] + m[9] * m[7] * m[14] +
           m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
  inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] -
           m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
  inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] + m[8] * m[7] * m[13] +
           m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
  inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] -
            m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
  inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] -
           m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
  inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] + m[8] * m[3] * m[14] +
           m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
  inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] - m[8] * m[3] * m[13] -
           m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
  inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] + m[8] * m[2] * m[13] +
            m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
  inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] +
           m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
  inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] - m[4] * m[3] * m[14] -
           m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
  inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] + m[4] * m[3] * m[13] +
            m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
  inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] - m[4] * m[2] * m[13] -
            m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
  inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] - m[5] * m[3] * m[10] -
           m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
  inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] +
           m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
  inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] -
            m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
  inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] +
            m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
  const float det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
  const float s = det != 0.0f ? 1.0f / det : 0.0f;
  for (float& x : inv) x *= s;
  return r;
}

Vec3 unproject(const Mat4& inv, float x, float y, float z) {
  const float v[4] = {x, y, z, 1.0f};
  float o[4] = {0, 0, 0, 0};
  for (int row = 0; row < 4; ++row)
    for (int k = 0; k < 4; ++k) o[row] += inv.at(row, k) * v[k];
  return Vec3{o[0], o[1], o[2]} * (1.0f / o[3]);
}

}  // namespace

Ray pixel_ray(const Mat4& view, const Mat4& projection, float x, float y, float width,
              float height) {
  const Mat4 inv = inverse(projection * view);
  const float nx = 2.0f * x / width - 1.0f, ny = 1.0f - 2.0f * y / height;
  const Vec3 a = unproject(inv, nx, ny, -1.0f), b = unproject(inv, nx, ny, 1.0f);
  return {a, normalize(b - a)};
}

bool intersect_plane(const Ray& ray, Vec3 point, Vec3 n, Vec3& hit) {
  const float d = dot(ray.direction, n);
  if (std::fabs(d) < 1e-6f) return false;
  const float t = dot(point - ray.origin, n) / d;
  if (t < 0.0f) return false;
  hit = ray.origin + ray.direction * t;
  return true;
}

Mat4 shift_image(const Mat4& projection, float ndc_dx) {
  Mat4 shift = Mat4::identity();
  shift.at(0, 3) = ndc_dx;  // x' = x + dx w, so x'/w = x/w + dx
  return shift * projection;
}

}  // namespace fg::viewer
