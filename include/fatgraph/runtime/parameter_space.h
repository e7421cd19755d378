// A fat edge's 2D parameter space (Shin & Oh section 4; DESIGN.md step 7):
// the plane in which one joint's position, at one time of the edge, spreads
// across blends of the edge's members, with a regular grid of blend weights
// over it. A control (u, v) or a target point picks weights by a bilinear
// lookup into that grid: constant time, no allocation.
//
// Frames and units. Positions are metres in the edge's start frame (origin
// at the root on the floor when the edge starts, +Z its heading, +Y up, +X
// to the character's left; runtime/asset.h). A point of the plane is
// origin + a axis_u + b axis_v, where (a, b) are its plane coordinates in
// metres; the grid spans [u_min, u_max] x [v_min, v_max] of them with
// `grid` points per side, corners included, and the control (u, v) in
// [-1, 1]^2 maps linearly onto that box (u = -1 at u_min, +1 at u_max).
// axis_u points to the character's right where the plane allows it, axis_v
// up on an upright plane and along the start heading on a flat one.
#pragma once

#include <cstdint>
#include <span>

#include "fatgraph/core/vec3.h"

namespace fg::rt {

class Asset;

// Limits checked on load.
inline constexpr int kMinGrid = 2;
inline constexpr int kMaxGrid = 256;
inline constexpr int kMaxHullPoints = 4096;
inline constexpr int kMaxGridEntries = 64;  // non-zero weights of one grid point

struct ParameterSpace {
  std::int32_t fat_edge = 0;
  std::int32_t joint = 0;             // the joint of interest
  float time = 0.0f;                  // on the edge's reference timeline, in reference frames
  std::int32_t grid = 0;              // points per side
  Vec3 origin{};                      // the samples' mean (start frame, metres)
  Vec3 axis_u{}, axis_v{}, normal{};  // orthonormal
  float u_min = 0.0f, u_max = 0.0f, v_min = 0.0f, v_max = 0.0f;  // plane coordinates
  float residual = 0.0f;         // RMS distance of the samples from the plane (metres)
  std::int32_t first_point = 0;  // into Asset::grid_points; grid * grid, row by row in v
  std::int32_t first_hull = 0;   // into Asset::hull; the samples' convex hull,
  std::int32_t hull_count = 0;   // counter-clockwise in (a, b), >= 1 point
};

// Plane coordinates (a, b), metres.
struct PlanePoint {
  float a = 0.0f;
  float b = 0.0f;
};

// The weights of one grid point: `count` entries from `first` in
// Asset::grid_entries, summing to 1, and where the joint lands with them
// (plane coordinates, measured by playing them at build time).
struct GridPoint {
  std::int32_t first = 0;
  std::int16_t count = 0;
  // 0: reachable (the joint lands within the build's tolerance of the grid
  // point); 1: not reachable (outside the samples' hull, or no blend found
  // that gets there: the weights are the best found, landing at `reached`);
  // 2: reachable by extrapolation (some weights negative; only in spaces
  // built with extrapolation).
  std::int16_t kind = 0;
  PlanePoint reached{};
};

struct GridEntry {
  std::int32_t member = 0;  // index among the fat edge's members
  float weight = 0.0f;      // > 0, or < 0 only in an extrapolated point
};

// The parameter space of a fat edge, or null when it has none.
const ParameterSpace* find_parameter_space(const Asset& asset, int fat_edge);

// Control (u, v), clamped to [-1, 1]^2, to plane coordinates, and back
// (plane coordinates outside the box give controls outside [-1, 1]).
PlanePoint control_to_plane(const ParameterSpace& space, float u, float v);
void plane_to_control(const ParameterSpace& space, PlanePoint p, float& u, float& v);

// Start-frame position of a plane point, and the plane point of a position
// (its orthogonal projection; `off_plane` receives the signed distance).
Vec3 plane_to_position(const ParameterSpace& space, PlanePoint p);
PlanePoint position_to_plane(const ParameterSpace& space, Vec3 position,
                             float* off_plane = nullptr);

// The hull point nearest `p` (p itself when inside) and its distance.
PlanePoint nearest_hull_point(const Asset& asset, const ParameterSpace& space, PlanePoint p,
                              float& distance);

// Whether the space is a locomotion space: its joint of interest is the
// root (joint 0) at the edge's last reference frame, so that a target is
// where the root ends the edge (Character::set_target refines those).
bool is_locomotion_space(const Asset& asset, const ParameterSpace& space);

// Whether plane point p lies in the reachable region: inside the grid's box
// in a cell whose four corners are reachable (GridPoint::kind 0 or 2).
bool is_reachable(const Asset& asset, const ParameterSpace& space, PlanePoint p);

// Where to aim for plane point p: p's own control when it is reachable,
// else the control of the reachable grid point landing nearest p (any grid
// point when none is reachable). `distance` receives how far the expected
// landing point (`expected`) is from p: 0 when reachable. O(grid^2) when
// not reachable.
void aim(const Asset& asset, const ParameterSpace& space, PlanePoint p, float& u, float& v,
         PlanePoint& expected, float& distance);

// The weights of control (u, v): the bilinear mix of the four grid points
// around it, written into `weights` (the edge's member count, zeroed first;
// they sum to 1). Allocates nothing; the cost is that of the member count
// plus the grid points' entries. Precondition: `weights` has member_count
// entries.
void control_weights(const Asset& asset, const ParameterSpace& space, float u, float v,
                     std::span<float> weights);

}  // namespace fg::rt
