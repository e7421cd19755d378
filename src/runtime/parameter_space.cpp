#include "fatgraph/runtime/parameter_space.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/assert.h"
#include "fatgraph/runtime/asset.h"

namespace fg::rt {

const ParameterSpace* find_parameter_space(const Asset& asset, int fat_edge) {
  for (const ParameterSpace& s : asset.parameter_spaces())
    if (s.fat_edge == fat_edge) return &s;
  return nullptr;
}

PlanePoint control_to_plane(const ParameterSpace& space, float u, float v) {
  u = std::clamp(u, -1.0f, 1.0f);
  v = std::clamp(v, -1.0f, 1.0f);
  return {space.u_min + 0.5f * (u + 1.0f) * (space.u_max - space.u_min),
          space.v_min + 0.5f * (v + 1.0f) * (space.v_max - space.v_min)};
}

void plane_to_control(const ParameterSpace& space, PlanePoint p, float& u, float& v) {
  // A box of zero width (all samples on a line) maps onto its middle.
  const float du = space.u_max - space.u_min, dv = space.v_max - space.v_min;
  u = du > 0.0f ? 2.0f * (p.a - space.u_min) / du - 1.0f : 0.0f;
  v = dv > 0.0f ? 2.0f * (p.b - space.v_min) / dv - 1.0f : 0.0f;
}

Vec3 plane_to_position(const ParameterSpace& space, PlanePoint p) {
  return space.origin + space.axis_u * p.a + space.axis_v * p.b;
}

PlanePoint position_to_plane(const ParameterSpace& space, Vec3 position, float* off_plane) {
  const Vec3 d = position - space.origin;
  if (off_plane) *off_plane = dot(d, space.normal);
  return {dot(d, space.axis_u), dot(d, space.axis_v)};
}

PlanePoint nearest_hull_point(const Asset& asset, const ParameterSpace& space, PlanePoint p,
                              float& distance) {
  const PlanePoint* hull = asset.hull().data() + space.first_hull;
  const int n = space.hull_count;
  if (n == 1) {
    distance = std::hypot(p.a - hull[0].a, p.b - hull[0].b);
    return hull[0];
  }
  // Inside a counter-clockwise convex polygon every edge has p on its left.
  bool inside = n >= 3;
  float best = INFINITY;
  PlanePoint nearest = hull[0];
  for (int i = 0; i < n; ++i) {
    const PlanePoint a = hull[i], b = hull[(i + 1) % n];
    const float ex = b.a - a.a, ey = b.b - a.b;
    const float px = p.a - a.a, py = p.b - a.b;
    if (ex * py - ey * px < 0.0f) inside = false;
    const float len2 = ex * ex + ey * ey;
    const float t = len2 > 0.0f ? std::clamp((px * ex + py * ey) / len2, 0.0f, 1.0f) : 0.0f;
    const PlanePoint q{a.a + t * ex, a.b + t * ey};
    const float d = std::hypot(p.a - q.a, p.b - q.b);
    if (d < best) {
      best = d;
      nearest = q;
    }
  }
  if (inside) {
    distance = 0.0f;
    return p;
  }
  distance = best;
  return nearest;
}

bool is_locomotion_space(const Asset& asset, const ParameterSpace& space) {
  const int last = asset.reference_segment(space.fat_edge).frame_count - 1;
  return space.joint == 0 && std::fabs(space.time - static_cast<float>(last)) <= 0.5f;
}

bool is_reachable(const Asset& asset, const ParameterSpace& space, PlanePoint p) {
  float u, v;
  plane_to_control(space, p, u, v);
  if (!(u >= -1.0f && u <= 1.0f && v >= -1.0f && v <= 1.0f)) return false;
  const int g = space.grid;
  const float gu = 0.5f * (u + 1.0f) * static_cast<float>(g - 1);
  const float gv = 0.5f * (v + 1.0f) * static_cast<float>(g - 1);
  const int i = std::min(static_cast<int>(gu), g - 2);
  const int j = std::min(static_cast<int>(gv), g - 2);
  const GridPoint* grid = asset.grid_points().data() + space.first_point;
  return grid[j * g + i].kind != 1 && grid[j * g + i + 1].kind != 1 &&
         grid[(j + 1) * g + i].kind != 1 && grid[(j + 1) * g + i + 1].kind != 1;
}

void aim(const Asset& asset, const ParameterSpace& space, PlanePoint p, float& u, float& v,
         PlanePoint& expected, float& distance) {
  if (is_reachable(asset, space, p)) {
    plane_to_control(space, p, u, v);
    expected = p;
    distance = 0.0f;
    return;
  }
  const int g = space.grid;
  const GridPoint* grid = asset.grid_points().data() + space.first_point;
  int best = -1;
  float best_d = INFINITY;
  for (int pass = 0; pass < 2 && best < 0; ++pass)  // reachable points first
    for (int k = 0; k < g * g; ++k) {
      if (pass == 0 && grid[k].kind == 1) continue;
      const float d = std::hypot(grid[k].reached.a - p.a, grid[k].reached.b - p.b);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
  u = -1.0f + 2.0f * static_cast<float>(best % g) / static_cast<float>(g - 1);
  v = -1.0f + 2.0f * static_cast<float>(best / g) / static_cast<float>(g - 1);
  expected = grid[best].reached;
  distance = best_d;
}

void control_weights(const Asset& asset, const ParameterSpace& space, float u, float v,
                     std::span<float> weights) {
  FG_ASSERT(space.fat_edge >= 0 &&
                static_cast<std::size_t>(space.fat_edge) < asset.fat_edges().size() &&
                weights.size() ==
                    static_cast<std::size_t>(
                        asset.fat_edges()[static_cast<std::size_t>(space.fat_edge)].member_count),
            "control_weights: one weight per member of the space's fat edge");
  std::fill(weights.begin(), weights.end(), 0.0f);
  const int g = space.grid;
  // Grid coordinates of (u, v): 0 .. g - 1 over [-1, 1].
  const float gu = 0.5f * (std::clamp(u, -1.0f, 1.0f) + 1.0f) * static_cast<float>(g - 1);
  const float gv = 0.5f * (std::clamp(v, -1.0f, 1.0f) + 1.0f) * static_cast<float>(g - 1);
  const int i = std::min(static_cast<int>(gu), g - 2);
  const int j = std::min(static_cast<int>(gv), g - 2);
  const float fu = gu - static_cast<float>(i), fv = gv - static_cast<float>(j);
  const float corner[4] = {(1.0f - fu) * (1.0f - fv), fu * (1.0f - fv), (1.0f - fu) * fv, fu * fv};
  const int index[4] = {j * g + i, j * g + i + 1, (j + 1) * g + i, (j + 1) * g + i + 1};
  for (int c = 0; c < 4; ++c) {
    if (corner[c] == 0.0f) continue;
    const GridPoint& point =
        asset.grid_points()[static_cast<std::size_t>(space.first_point + index[c])];
    const GridEntry* e = asset.grid_entries().data() + point.first;
    for (int k = 0; k < point.count; ++k)
      weights[static_cast<std::size_t>(e[k].member)] += corner[c] * e[k].weight;
  }
}

}  // namespace fg::rt
