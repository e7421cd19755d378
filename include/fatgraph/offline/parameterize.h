// Building a fat edge's 2D parameter space (Shin & Oh section 4; DESIGN.md
// step 7; runtime/parameter_space.h says what the run time gets).
//
// Steps: choose the joint of interest and the time instance (automatically
// unless given); sample a few hundred weight vectors over the edge's members
// and play each with the run time's own Character, from the edge's start at
// the origin, up to that time, recording where the joint is (so the grid
// predicts exactly what the run time will do, time warping and root motion
// included); fit the plane by PCA; pick the control axes; triangulate the
// projected samples (CGAL's Delaunay triangulation); fill a regular grid
// with barycentric mixes of the samples' weights, points outside the hull
// taking the nearest hull point's; correct the weights of grid points that
// the run time's own play shows to miss.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/runtime/asset.h"

namespace fg {

// An edge is locomotion-like when, on average over its members, it moves
// the root by more than this fraction of the character's height or turns
// it by more than kLocomotionTurn radians. A walking cycle of two steps
// covers about 0.8 heights (1.4 m for 1.7 m), one step 0.43-0.48 (CMU 16's
// walks, HDM05's sneaking); the shared kicks and tennis move under 0.4.
inline constexpr double kLocomotionTravel = 0.4;
inline constexpr double kLocomotionTurn = 0.5;  // about 29 degrees

// Most Gauss-Newton rounds a grid point's correction may take
// (ParameterizeOptions::refine_rounds).
inline constexpr int kMaxRefineRounds = 64;

struct ParameterizeOptions {
  // Joint of interest, or -1 for the automatic choice. [Limit] -1..joints - 1.
  int joint = -1;
  // Reference frame of the edge, or < 0 for the automatic choice.
  // [Units] reference frames. [Limit] up to the edge's last frame, finite.
  double time = -1.0;
  // Weight vectors (and at least the member count: every one-hot is one).
  // [Limit] kMinParameterSamples..kMaxParameterSamples.
  int samples = kDefaultParameterSamples;
  // Points per side. [Limit] rt::kMinGrid..rt::kMaxGrid.
  int grid = kDefaultParameterGrid;
  std::uint64_t seed = 1;
  // Grid weights below this are dropped (and the rest renormalised), and at
  // most kept_weights are kept per grid point: fewer members to blend at run
  // time for a loss `evaluate_parameterization` measures.
  // [Limit] min_weight in [0, 0.5); kept_weights 1..rt::kMaxGridEntries.
  double min_weight = 0.01;
  int kept_weights = 16;
  // Correction (parameterize.cpp says why): grid points inside the hull
  // whose weights put the joint farther than refine_tolerance x height from
  // them get up to refine_rounds Gauss-Newton steps; 0 = the paper's plain
  // barycentric grid. [Limit] refine_rounds 0..kMaxRefineRounds;
  // refine_tolerance [Units] heights, in (0, 1].
  int refine_rounds = 8;
  double refine_tolerance = 0.002;
  // A grid point is reachable when its weights put the joint within this
  // fraction of the height of its point on the plane, in 3D (the joint's
  // spread off the plane included: a walk's root height varies by a few
  // millimetres whatever the weights). [Units] heights. [Limit] (0, 1].
  double reach_tolerance = 0.005;
  // Extrapolation beyond the convex blends (off by default): grid points no
  // convex blend reaches may take weights down to -extrapolation_bound.
  // [Limit] (0, kMaxExtrapolationBound].
  bool extrapolate = false;
  double extrapolation_bound = kDefaultExtrapolationBound;
};

struct ParameterSample {
  std::vector<float> weights;  // member count, sum 1
  Vec3 position{};             // the joint, in the edge's start frame (metres)
  rt::PlanePoint plane{};      // its plane coordinates
};

struct Parameterization {
  // first_point / first_hull count from 0 in the vectors below.
  rt::ParameterSpace space;
  std::vector<rt::GridPoint> grid_points;
  std::vector<rt::GridEntry> grid_entries;
  std::vector<rt::PlanePoint> hull;
  std::vector<ParameterSample> samples;
  std::vector<std::array<int, 3>> triangles;  // Delaunay, indices into samples
  bool locomotion = false;
  bool automatic_joint = false, automatic_time = false;
  int corrected_points = 0;   // grid points the correction worked on
  int unresolved_points = 0;  // of those, still farther than the tolerance
};

// The joint's position at reference frame `time` of fat edge `fat_edge`
// played by the run time with `weights` (member count, non-negative, not all
// zero) from the edge's start at the origin facing +Z. Times past the last
// reference frame are clamped just before it (the next edge would start).
[[nodiscard]] Result<Vec3> reached_position(const rt::Asset& asset, int fat_edge,
                                            std::span<const float> weights, int joint, double time);

// Errors: an edge out of range or with fewer than 2 members (nothing to
// parameterize), a joint or time out of range, sample or grid counts out of
// range.
[[nodiscard]] Result<Parameterization> parameterize_edge(const rt::Asset& asset, int fat_edge,
                                                         const ParameterizeOptions& options = {});

// Puts `p` into the asset data, replacing the edge's old parameter space.
// The data need Asset::build() again before a character plays them.
void install_parameterization(rt::AssetData& asset, const Parameterization& p);

// `asset` with `p` installed, validated again (errors named after `name`):
// a parameter space from elsewhere (a file, an editor) may not fit it.
[[nodiscard]] Result<rt::Asset> with_parameterization(rt::Asset asset, const Parameterization& p,
                                                      const std::string& name);

// Figures of evaluate_parameterization, as fractions of the height.
struct ErrorStats {
  int count = 0;
  double mean = 0.0, p95 = 0.0, max = 0.0;
};

struct ParameterEvaluation {
  // Random targets in the plane inside the reachable region (rt::is_reachable:
  // grid cells whose four corners reach their points): distance from the
  // target to where the looked-up blend puts the joint.
  ErrorStats inside;
  // The same in cells that extrapolation added (a corner of kind 2); empty
  // for a space built without it.
  ErrorStats extrapolated;
  // Random targets in the plane outside it (up to half the box's size beyond
  // the box): distance to the target (at least the distance to the region),
  // and distance from the point the run time aims at instead (rt::aim) to
  // the joint.
  ErrorStats outside_to_target;
  ErrorStats outside_to_clamped;
  double outside_distance_mean = 0.0;  // target to the aimed point, fraction of height
  // Targets that are reachable in 3D: where random sparse blends (2 to 4
  // members) put the joint, those whose plane point lies in the reachable
  // region. Aimed as the run time aims (projected on the plane): distance
  // from the target to where the looked-up blend puts the joint. Unlike
  // `inside`, this leaves out the plane's own misfit for targets off the
  // surface the blends reach.
  ErrorStats blended;
  int reachable_grid_points = 0;
};

// Errors: the edge has no parameter space.
[[nodiscard]] Result<ParameterEvaluation> evaluate_parameterization(const rt::Asset& asset,
                                                                    int fat_edge, int targets,
                                                                    std::uint64_t seed = 7);

}  // namespace fg
