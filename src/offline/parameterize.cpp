#include "fatgraph/offline/parameterize.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/random.h"
#include "fatgraph/runtime/character.h"

namespace fg {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

// A character at the start of `fat_edge`, at the origin facing +Z, without
// inertialization (nothing before the edge to hide).
Result<rt::Character> edge_player(const rt::Asset& asset, int fat_edge) {
  rt::CharacterOptions o;
  o.start_edge = fat_edge;
  o.inertialization_halflife = 0.0f;
  o.blend_iterations = 2;
  o.max_negative_weight = 1.0f;  // extrapolated blends are played too
  return rt::Character::create(asset, o);
}

// Plays `c` forward until its reference time reaches `t` (never past the
// edge's end: the caller clamps t before it). Steps of at most one frame, as
// a game would update, the last one shortened to land on t.
void play_to(rt::Character& c, float t) {
  // The rate of Eq. (2) is constant on each reference piece [r, r + 1], so
  // a step that ends at or before the piece's end lands where it aims.
  const float frame = 1.0f / static_cast<float>(c.asset().fps());
  const std::uint64_t edge = c.edges_started();
  for (int guard = 0; guard < 1 << 16 && c.reference_frame() < t - 1e-4f; ++guard) {
    const float now = c.reference_frame();
    // A time a rounding error short of a piece's end aims at the next one
    // (else the step would shrink to nothing there).
    const float aim = std::min(t, std::floor(now + 1e-3f) + 1.0f);
    const float dt = std::min(frame, (aim - now) / c.reference_speed());
    if (!(dt > 1e-9f)) break;
    c.update(dt);
    if (c.edges_started() != edge) break;  // never past the edge's end
  }
}

float last_time(const rt::Asset& asset, int fat_edge) {
  // Just before the end: at the end itself the next edge would start.
  return static_cast<float>(asset.reference_segment(fat_edge).frame_count - 1) - 1e-3f;
}

Vec3 joint_position(rt::Character& c, int joint) {
  return c.forward_kinematics()[static_cast<std::size_t>(joint)].translation;
}

std::vector<float> one_hot(int members, int m) {
  std::vector<float> w(static_cast<std::size_t>(members), 0.0f);
  w[static_cast<std::size_t>(m)] = 1.0f;
  return w;
}

// Weight vectors: every one-hot (the extremes of the reachable region),
// random sparse convex mixes of 2-4 members (they fill the region towards
// its boundary, which pairs of extreme members span), and a tenth dense
// mixes of every member (the middle).
std::vector<std::vector<float>> sample_weights(int members, int count, std::uint64_t seed) {
  std::uint64_t state = seed;
  std::vector<std::vector<float>> out;
  for (int m = 0; m < members; ++m) out.push_back(one_hot(members, m));
  const int total = std::max(count, members);
  const int dense = members > 2 ? (total - members) / 10 : 0;
  auto exponential = [&] { return -std::log(1.0 - uniform(state)); };
  while (static_cast<int>(out.size()) < total - dense) {
    const int k = std::min(members, 2 + static_cast<int>(next_random(state) % 3));
    std::vector<float> w(static_cast<std::size_t>(members), 0.0f);
    // k distinct members (a partial Fisher-Yates over the indices).
    std::vector<int> pick(static_cast<std::size_t>(members));
    std::iota(pick.begin(), pick.end(), 0);
    double sum = 0.0;
    for (int i = 0; i < k; ++i) {
      const auto j =
          static_cast<std::size_t>(i) +
          static_cast<std::size_t>(next_random(state) % static_cast<std::uint64_t>(members - i));
      std::swap(pick[static_cast<std::size_t>(i)], pick[j]);
      const double e = exponential();
      w[static_cast<std::size_t>(pick[static_cast<std::size_t>(i)])] = static_cast<float>(e);
      sum += e;
    }
    for (float& x : w) x = static_cast<float>(x / sum);
    out.push_back(std::move(w));
  }
  while (static_cast<int>(out.size()) < total) {
    std::vector<float> w(static_cast<std::size_t>(members));
    double sum = 0.0;
    for (float& x : w) {
      x = static_cast<float>(exponential());
      sum += x;
    }
    for (float& x : w) x = static_cast<float>(x / sum);
    out.push_back(std::move(w));
  }
  return out;
}

struct Choice {
  int joint = 0;
  float time = 0.0f;
  bool locomotion = false;
};

// DESIGN.md step 7's defaults: the root at the end for locomotion-like
// edges, else the joint and reference frame where the members' one-hot
// positions spread most (largest mean squared distance from their mean).
Result<Choice> choose_joint_and_time(const rt::Asset& asset, int fat_edge, int joint, double time) {
  const rt::FatEdge& e = asset.fat_edges()[static_cast<std::size_t>(fat_edge)];
  const int frames = asset.reference_segment(fat_edge).frame_count;
  const int joints = asset.joint_count();
  // One-hot plays of every member, positions of every joint at every
  // integer reference frame: [member][frame][joint].
  std::vector<std::vector<Vec3>> positions(static_cast<std::size_t>(e.member_count));
  double travel = 0.0, turn = 0.0;
  for (int m = 0; m < e.member_count; ++m) {
    Result<rt::Character> c = edge_player(asset, fat_edge);
    if (!c) return c.error();
    if (Status s = c->set_weights(fat_edge, one_hot(e.member_count, m)); !s) return s.error();
    auto& p = positions[static_cast<std::size_t>(m)];
    p.resize(static_cast<std::size_t>(frames) * static_cast<std::size_t>(joints));
    for (int r = 0; r < frames; ++r) {
      play_to(*c, std::min(static_cast<float>(r), last_time(asset, fat_edge)));
      const std::span<const Transform> g = c->forward_kinematics();
      for (int j = 0; j < joints; ++j)
        p[static_cast<std::size_t>(r * joints + j)] = g[static_cast<std::size_t>(j)].translation;
    }
    const Vec3 end = c->root().translation;
    travel += std::hypot(end.x, end.z);
    turn += std::fabs(c->heading());
  }
  travel /= e.member_count;
  turn /= e.member_count;
  Choice choice;
  choice.locomotion = travel > kLocomotionTravel * asset.height() || turn > kLocomotionTurn;
  if (choice.locomotion && joint < 0 && time < 0.0) {
    choice.joint = 0;
    choice.time = static_cast<float>(frames - 1);
    return choice;
  }
  double best = -1.0;
  for (int r = 0; r < frames; ++r) {
    if (time >= 0.0 && r != static_cast<int>(std::lround(time))) continue;
    for (int j = 0; j < joints; ++j) {
      if (joint >= 0 && j != joint) continue;
      Vec3 mean{};
      for (const auto& p : positions) mean = mean + p[static_cast<std::size_t>(r * joints + j)];
      mean = mean * (1.0f / static_cast<float>(e.member_count));
      double spread = 0.0;
      for (const auto& p : positions) {
        const Vec3 d = p[static_cast<std::size_t>(r * joints + j)] - mean;
        spread += static_cast<double>(dot(d, d));
      }
      if (spread > best) {
        best = spread;
        choice.joint = j;
        choice.time = static_cast<float>(r);
      }
    }
  }
  if (time >= 0.0) choice.time = static_cast<float>(time);
  return choice;
}

double cross2(rt::PlanePoint o, rt::PlanePoint a, rt::PlanePoint b) {
  return static_cast<double>(a.a - o.a) * (b.b - o.b) -
         static_cast<double>(a.b - o.b) * (b.a - o.a);
}

// Adds w * weights of sample s into `acc`.
void add_weights(std::vector<double>& acc, const std::vector<float>& weights, double w) {
  for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += w * weights[i];
}

// Only the largest weights (at most kept_weights, none below min_weight)
// kept and renormalised.
std::vector<float> prune_weights(const std::vector<float>& acc,
                                 const ParameterizeOptions& options) {
  const std::size_t members = acc.size();
  std::vector<int> order(members);
  std::iota(order.begin(), order.end(), 0);
  // By magnitude: an extrapolated blend's negative weights count as much.
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return std::fabs(acc[static_cast<std::size_t>(x)]) >
           std::fabs(acc[static_cast<std::size_t>(y)]);
  });
  double kept = 0.0;
  int count = 0;
  for (int m : order) {
    const double w = acc[static_cast<std::size_t>(m)];
    if (count == options.kept_weights || (count > 0 && std::fabs(w) < options.min_weight)) break;
    kept += w;
    ++count;
  }
  if (!(kept > 0.0)) {  // cannot happen for weights summing to 1; stay safe
    std::vector<float> one(members, 0.0f);
    one[static_cast<std::size_t>(order[0])] = 1.0f;
    return one;
  }
  std::vector<float> weights(members, 0.0f);
  for (int k = 0; k < count; ++k) {
    const auto m = static_cast<std::size_t>(order[static_cast<std::size_t>(k)]);
    weights[m] = static_cast<float>(acc[m] / kept);
  }
  return weights;
}

// The hull of the triangulated samples, counter-clockwise, as sample
// indices (the two extremes of a line, or one point, when the samples do
// not span the plane).
std::vector<int> hull_samples(const Delaunay& dt, const Parameterization& out) {
  std::vector<int> hull;
  if (dt.dimension() == 2) {
    auto c = dt.incident_vertices(dt.infinite_vertex()), done = c;
    do {
      hull.push_back(c->info());
    } while (++c != done);
    double area = 0.0;
    for (std::size_t i = 0; i < hull.size(); ++i)
      area += cross2({0, 0}, out.samples[static_cast<std::size_t>(hull[i])].plane,
                     out.samples[static_cast<std::size_t>(hull[(i + 1) % hull.size()])].plane);
    if (area < 0.0) std::reverse(hull.begin(), hull.end());
    return hull;
  }
  const auto [lo, hi] = std::minmax_element(out.samples.begin(), out.samples.end(),
                                            [](const ParameterSample& a, const ParameterSample& b) {
                                              return a.plane.a + a.plane.b < b.plane.a + b.plane.b;
                                            });
  hull.push_back(static_cast<int>(lo - out.samples.begin()));
  if (hi->plane.a != lo->plane.a || hi->plane.b != lo->plane.b)
    hull.push_back(static_cast<int>(hi - out.samples.begin()));
  return hull;
}

// The weights the grid gives plane point q: the barycentric mix of its
// triangle's samples (true), or outside the hull the mix of the two hull
// samples around the nearest hull point (false); then only the largest
// (at most kept_weights, none below min_weight) kept and renormalised.
bool grid_weights(const Delaunay& dt, const Parameterization& out, rt::PlanePoint q,
                  const ParameterizeOptions& options, std::vector<float>& weights) {
  const std::size_t members = out.samples[0].weights.size();
  std::vector<double> acc(members, 0.0);
  bool inside = false;
  if (dt.dimension() == 2) {
    Delaunay::Locate_type type;
    int li;
    const Delaunay::Face_handle f = dt.locate(Kernel::Point_2(q.a, q.b), type, li);
    if (type != Delaunay::OUTSIDE_CONVEX_HULL && type != Delaunay::OUTSIDE_AFFINE_HULL &&
        !dt.is_infinite(f)) {
      const rt::PlanePoint a = out.samples[static_cast<std::size_t>(f->vertex(0)->info())].plane;
      const rt::PlanePoint b = out.samples[static_cast<std::size_t>(f->vertex(1)->info())].plane;
      const rt::PlanePoint c = out.samples[static_cast<std::size_t>(f->vertex(2)->info())].plane;
      const double area = cross2(a, b, c);
      if (area != 0.0) {
        const double la = cross2(q, b, c) / area, lb = cross2(a, q, c) / area;
        const double l[3] = {std::max(0.0, la), std::max(0.0, lb), std::max(0.0, 1.0 - la - lb)};
        for (int k = 0; k < 3; ++k)
          add_weights(acc, out.samples[static_cast<std::size_t>(f->vertex(k)->info())].weights,
                      l[k]);
        inside = true;
      }
    }
  }
  if (!inside) {
    const std::vector<int> hull = hull_samples(dt, out);
    double best = INFINITY, t_best = 0.0;
    std::size_t h0 = 0, h1 = 0;
    for (std::size_t h = 0; h < hull.size(); ++h) {
      const std::size_t k = (h + 1) % hull.size();
      const rt::PlanePoint a = out.samples[static_cast<std::size_t>(hull[h])].plane;
      const rt::PlanePoint b = out.samples[static_cast<std::size_t>(hull[k])].plane;
      const double ex = b.a - a.a, ey = b.b - a.b;
      const double len2 = ex * ex + ey * ey;
      const double t =
          len2 > 0.0 ? std::clamp(((q.a - a.a) * ex + (q.b - a.b) * ey) / len2, 0.0, 1.0) : 0.0;
      const double d = std::hypot(q.a - (a.a + t * ex), q.b - (a.b + t * ey));
      if (d < best) {
        best = d;
        h0 = h;
        h1 = k;
        t_best = t;
      }
    }
    add_weights(acc, out.samples[static_cast<std::size_t>(hull[h0])].weights, 1.0 - t_best);
    add_weights(acc, out.samples[static_cast<std::size_t>(hull[h1])].weights, t_best);
  }
  weights.assign(acc.begin(), acc.end());
  weights = prune_weights(weights, options);
  return inside;
}

}  // namespace

Result<Vec3> reached_position(const rt::Asset& asset, int fat_edge, std::span<const float> weights,
                              int joint, double time) {
  if (joint < 0 || joint >= asset.joint_count())
    return Error{"", 0, "joint " + std::to_string(joint) + " does not exist",
                 ErrorCode::kInvalidArgument, "joint"};
  Result<rt::Character> c = edge_player(asset, fat_edge);
  if (!c) return c.error();
  if (Status s = c->set_weights(fat_edge, weights); !s) return s.error();
  play_to(*c, std::min(static_cast<float>(time), last_time(asset, fat_edge)));
  return joint_position(*c, joint);
}

namespace {

// The checks of parameterize_edge's documented errors, before any work.
Status check_parameterize_request(const rt::Asset& asset, int fat_edge,
                                  const ParameterizeOptions& options) {
  auto fail = [](std::string m) -> Status {
    return Error{"", 0, std::move(m), ErrorCode::kInvalidArgument};
  };
  if (fat_edge < 0 || fat_edge >= static_cast<int>(asset.fat_edges().size()))
    return fail("fat edge " + std::to_string(fat_edge) + " does not exist");
  const rt::FatEdge& e = asset.fat_edges()[static_cast<std::size_t>(fat_edge)];
  if (e.member_count < 2)
    return fail("fat edge " + std::to_string(fat_edge) +
                " has one member: there is nothing to blend, so no parameter space");
  const int frames = asset.reference_segment(fat_edge).frame_count;
  if (options.joint < -1 || options.joint >= asset.joint_count())
    return fail("joint " + std::to_string(options.joint) + " does not exist");
  if (!(std::isfinite(options.time) && options.time <= frames - 1))
    return fail("time " + std::to_string(options.time) + " lies past the edge's last frame (" +
                std::to_string(frames - 1) + ")");
  if (options.samples < kMinParameterSamples || options.samples > kMaxParameterSamples)
    return fail("samples must be between " + std::to_string(kMinParameterSamples) + " and " +
                std::to_string(kMaxParameterSamples));
  if (options.grid < rt::kMinGrid || options.grid > rt::kMaxGrid)
    return fail("the grid must have " + std::to_string(rt::kMinGrid) + " to " +
                std::to_string(rt::kMaxGrid) + " points per side");
  if (!(options.min_weight >= 0.0 && options.min_weight < 0.5) || options.kept_weights < 1 ||
      options.kept_weights > rt::kMaxGridEntries)
    return fail("bad weight pruning settings");
  if (options.extrapolate &&
      !(options.extrapolation_bound > 0.0 && options.extrapolation_bound <= kMaxExtrapolationBound))
    return fail("the extrapolation bound must be in (0, 1]");
  if (options.refine_rounds < 0 || options.refine_rounds > kMaxRefineRounds)
    return fail("refine rounds must be between 0 and " + std::to_string(kMaxRefineRounds));
  if (!(options.refine_tolerance > 0.0 && options.refine_tolerance <= 1.0) ||
      !(options.reach_tolerance > 0.0 && options.reach_tolerance <= 1.0))
    return fail("the refine and reach tolerances must be in (0, 1] (fractions of the height)");
  return Ok{};
}

// The plane through the samples' positions (PCA: the normal is the
// least-variance axis), its control axes, and every sample projected on it
// with the box they span.
void fit_plane(Parameterization& out) {
  rt::ParameterSpace& space = out.space;
  const std::size_t n = out.samples.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ParameterSample& s : out.samples)
    mean += Eigen::Vector3d(s.position.x, s.position.y, s.position.z);
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const ParameterSample& s : out.samples) {
    const Eigen::Vector3d d = Eigen::Vector3d(s.position.x, s.position.y, s.position.z) - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d normal = eig.eigenvectors().col(0);
  space.origin = {static_cast<float>(mean.x()), static_cast<float>(mean.y()),
                  static_cast<float>(mean.z())};
  space.residual = static_cast<float>(std::sqrt(std::max(0.0, eig.eigenvalues()(0))));

  // Control axes (DESIGN.md step 7): on an upright plane (normal more than
  // 45 degrees from vertical) v is the vertical projected on it, on a flat
  // one the start heading (+Z) projected; u is the in-plane perpendicular,
  // turned towards the character's right (-X) or, on a plane facing
  // sideways, forwards.
  const Eigen::Vector3d up(0, 1, 0), forward(0, 0, 1), right(-1, 0, 0);
  const bool upright = std::fabs(normal.dot(up)) < std::cos(M_PI / 4.0);
  const Eigen::Vector3d along = upright ? up : forward;
  Eigen::Vector3d v_axis = along - along.dot(normal) * normal;
  if (v_axis.norm() < 1e-6)
    v_axis = (upright ? forward : up) - normal * normal.dot(upright ? forward : up);
  v_axis.normalize();
  Eigen::Vector3d u_axis = v_axis.cross(normal).normalized();
  const double side = u_axis.dot(right);
  if (side < -1e-3 || (std::fabs(side) <= 1e-3 && u_axis.dot(forward) < 0.0)) u_axis = -u_axis;
  const Eigen::Vector3d n_axis = u_axis.cross(v_axis);
  auto vec = [](const Eigen::Vector3d& x) {
    return Vec3{static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())};
  };
  space.axis_u = vec(u_axis);
  space.axis_v = vec(v_axis);
  space.normal = vec(n_axis);

  space.u_min = space.v_min = INFINITY;
  space.u_max = space.v_max = -INFINITY;
  for (ParameterSample& s : out.samples) {
    s.plane = rt::position_to_plane(space, s.position);
    space.u_min = std::min(space.u_min, s.plane.a);
    space.u_max = std::max(space.u_max, s.plane.a);
    space.v_min = std::min(space.v_min, s.plane.b);
    space.v_max = std::max(space.v_max, s.plane.b);
  }
}

// The Delaunay triangulation of the projected samples, its triangles and
// its hull (counter-clockwise) in `out`.
Status triangulate(Delaunay& dt, Parameterization& out) {
  std::vector<std::pair<Kernel::Point_2, int>> points;
  for (std::size_t i = 0; i < out.samples.size(); ++i)
    points.emplace_back(Kernel::Point_2(out.samples[i].plane.a, out.samples[i].plane.b),
                        static_cast<int>(i));
  dt.insert(points.begin(), points.end());
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
    out.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  const std::vector<int> hull = hull_samples(dt, out);
  if (static_cast<int>(hull.size()) > rt::kMaxHullPoints)
    return Error{
        "", 0, "the samples' hull has more than " + std::to_string(rt::kMaxHullPoints) + " points",
        ErrorCode::kInvalidArgument};
  for (int h : hull) out.hull.push_back(out.samples[static_cast<std::size_t>(h)].plane);
  out.space.first_hull = 0;
  out.space.hull_count = static_cast<std::int32_t>(hull.size());
  return Ok{};
}

// The `count` samples nearest to q on the plane (fewer when there are
// fewer), nearest first.
std::vector<std::size_t> nearest_samples(const Parameterization& out, rt::PlanePoint q,
                                         std::size_t count) {
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t k = 0; k < out.samples.size(); ++k)
    near.emplace_back(std::hypot(static_cast<double>(out.samples[k].plane.a - q.a),
                                 static_cast<double>(out.samples[k].plane.b - q.b)),
                      k);
  const std::size_t n = std::min(count, near.size());
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(n), near.end());
  std::vector<std::size_t> found;
  for (std::size_t k = 0; k < n; ++k) found.push_back(near[k].second);
  return found;
}

// The members with positive `involvement`, the largest first, at most 10:
// the ones a Gauss-Newton correction moves.
std::vector<int> involved_members(const std::vector<double>& involvement) {
  std::vector<int> support;
  for (std::size_t m = 0; m < involvement.size(); ++m)
    if (involvement[m] > 0.0) support.push_back(static_cast<int>(m));
  std::sort(support.begin(), support.end(), [&](int x, int y) {
    return involvement[static_cast<std::size_t>(x)] > involvement[static_cast<std::size_t>(y)];
  });
  if (support.size() > 10) support.resize(10);
  return support;
}

// What the grid stages share: the edge, the plane, and where weights put
// the joint against where a grid point is.
struct GridSolver {
  const rt::Asset& asset;
  int fat_edge;
  const ParameterizeOptions& options;
  const rt::ParameterSpace& space;
  std::size_t members;
  int g;                   // points per side
  double tolerance;        // a miss the correction tries to remove (metres)
  double reach_tolerance;  // a miss a reachable point may have (metres)

  rt::PlanePoint grid_point(int i, int j) const {
    return rt::control_to_plane(space,
                                -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(g - 1),
                                -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(g - 1));
  }

  // Distance in 3D from where weights w put the joint (`at`, start frame)
  // to the grid point's position on the plane: off the plane counts too, so
  // the grid reaches the points a target names, not only their shadows.
  Result<double> miss(const std::vector<float>& w, rt::PlanePoint q, Vec3& at) const {
    Result<Vec3> r = reached_position(asset, fat_edge, w, space.joint, space.time);
    if (!r) return r.error();
    at = *r;
    return static_cast<double>(length(at - rt::plane_to_position(space, q)));
  }

  // Damped Gauss-Newton on the weights of `support` (sum kept at 1, none
  // below -floor), from w landing at `at` `best` away from q's point.
  Status gauss_newton(std::vector<float>& w, double& best, Vec3& at, rt::PlanePoint q,
                      const std::vector<int>& support, double floor) const {
    for (int it = 0; it < options.refine_rounds && best > tolerance; ++it) {
      // Directions towards each member's own motion: w + h (e_k - w).
      const double h = 0.05;
      const std::size_t n_s = support.size();
      Eigen::MatrixXd jac(3, static_cast<Eigen::Index>(n_s));
      for (std::size_t k = 0; k < n_s; ++k) {
        std::vector<float> wk = w;
        for (std::size_t m = 0; m < members; ++m)
          wk[m] = static_cast<float>((1.0 - h) * w[m] +
                                     (m == static_cast<std::size_t>(support[k]) ? h : 0.0));
        Vec3 k_at;
        Result<double> d = miss(wk, q, k_at);
        if (!d) return d.error();
        jac(0, static_cast<Eigen::Index>(k)) = (k_at.x - at.x) / h;
        jac(1, static_cast<Eigen::Index>(k)) = (k_at.y - at.y) / h;
        jac(2, static_cast<Eigen::Index>(k)) = (k_at.z - at.z) / h;
      }
      const Vec3 goal = rt::plane_to_position(space, q);
      const Eigen::Vector3d err(goal.x - at.x, goal.y - at.y, goal.z - at.z);
      // Damped least squares (Levenberg): the smallest step that fixes the miss.
      const Eigen::MatrixXd jjt = jac * jac.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
      const Eigen::VectorXd step = jac.transpose() * jjt.ldlt().solve(err);
      bool improved = false;
      for (double scale = 1.0; scale >= 0.125 && !improved; scale *= 0.5) {
        std::vector<double> trial(w.begin(), w.end());
        double sum_c = 0.0;
        for (std::size_t k = 0; k < n_s; ++k) sum_c += scale * step(static_cast<Eigen::Index>(k));
        for (std::size_t m = 0; m < members; ++m) trial[m] *= 1.0 - sum_c;
        for (std::size_t k = 0; k < n_s; ++k)
          trial[static_cast<std::size_t>(support[k])] += scale * step(static_cast<Eigen::Index>(k));
        double total = 0.0;
        for (double& x : trial) total += (x = std::max(-floor, x));
        if (!(total > 0.0)) continue;
        std::vector<float> tw(members);
        bool within = true;  // the bound holds after normalising too
        for (std::size_t m = 0; m < members; ++m) {
          tw[m] = static_cast<float>(trial[m] / total);
          within = within && tw[m] >= -floor - 1e-6 && tw[m] <= 1.0 + floor + 1e-6;
        }
        if (!within) continue;
        Vec3 t_at;
        Result<double> d = miss(tw, q, t_at);
        if (!d) return d.error();
        if (*d < best) {
          best = *d;
          w = std::move(tw);
          at = t_at;
          improved = true;
        }
      }
      if (!improved) break;
    }
    return Ok{};
  }
};

// Per grid point (row-major): its weights, and whether it lies inside the
// samples' hull, is reachable by a convex blend, or by an extrapolated one.
struct GridSolution {
  std::vector<std::vector<float>> weights;
  std::vector<char> inside, reachable, extrapolated;
};

// Correction (beyond the paper). Barycentric mixing assumes the joint's
// position is linear in the weights across each triangle. Root motion
// integrates blended headings, so that fails between members that turn
// differently (a mix of a hard-left and a hard-right step goes straight and
// further than either), and across the long triangles that span sparse
// parts of the samples. So every grid point inside the hull plays its
// weights with the run time and, where the joint lands farther than
// refine_tolerance x height from the grid point, corrects them by a few
// Gauss-Newton steps on the simplex of the members involved, starting from
// the best of its barycentric mix, the nearest samples and the grid
// neighbours already solved (which also keeps neighbouring weights alike,
// so the run time's bilinear mix between them stays accurate).
Status solve_convex_grid(const GridSolver& s, const Delaunay& dt, Parameterization& out,
                         GridSolution& grid) {
  const int g = s.g;
  int corrected = 0, unresolved = 0;
  for (int j = 0; j < g; ++j) {
    for (int i = 0; i < g; ++i) {
      const std::size_t index = static_cast<std::size_t>(j * g + i);
      const rt::PlanePoint q = s.grid_point(i, j);
      std::vector<float> w;
      grid.inside[index] = grid_weights(dt, out, q, s.options, w) ? 1 : 0;
      if (!grid.inside[index]) {
        grid.weights[index] = std::move(w);
        continue;
      }
      // Candidates: the barycentric mix, the nearest samples, the solved
      // neighbours.
      std::vector<std::vector<float>> candidates{w};
      for (std::size_t k : nearest_samples(out, q, 4)) candidates.push_back(out.samples[k].weights);
      if (s.options.refine_rounds == 0) candidates.resize(1);
      if (s.options.refine_rounds > 0 && i > 0 && grid.reachable[index - 1])
        candidates.push_back(grid.weights[index - 1]);
      if (s.options.refine_rounds > 0 && j > 0 &&
          grid.reachable[index - static_cast<std::size_t>(g)])
        candidates.push_back(grid.weights[index - static_cast<std::size_t>(g)]);
      double best = INFINITY;
      Vec3 at{};
      for (const std::vector<float>& c : candidates) {
        Vec3 c_at;
        Result<double> d = s.miss(c, q, c_at);
        if (!d) return d.error();
        if (*d < best) {
          best = *d;
          w = c;
          at = c_at;
        }
        if (best <= s.tolerance) break;
      }
      if (best > s.tolerance) ++corrected;
      // The members involved: the candidates' non-zero ones, the largest first.
      std::vector<double> involvement(s.members, 0.0);
      for (const std::vector<float>& c : candidates)
        for (std::size_t m = 0; m < s.members; ++m) involvement[m] += c[m];
      if (Status st = s.gauss_newton(w, best, at, q, involved_members(involvement), 0.0); !st)
        return st.error();
      if (best > s.tolerance) ++unresolved;
      grid.reachable[index] = best <= s.reach_tolerance ? 1 : 0;
      grid.weights[index] = std::move(w);
    }
  }
  out.corrected_points = corrected;
  out.unresolved_points = unresolved;
  return Ok{};
}

// Extrapolation (beyond the paper, whose blends stay inside the members'
// reach): grid points no convex blend reaches try again with weights down
// to -extrapolation_bound (still summing to 1), over the members of their
// best blend and of the nearest samples. Those that then land within the
// tolerance become extrapolated points (GridPoint kind 2).
Status extrapolate_grid(const GridSolver& s, const Parameterization& out, GridSolution& grid) {
  const int g = s.g;
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const std::size_t index = static_cast<std::size_t>(j * g + i);
      if (grid.reachable[index]) continue;
      const rt::PlanePoint q = s.grid_point(i, j);
      std::vector<float> w = grid.weights[index];
      std::vector<double> involvement(s.members, 0.0);
      for (std::size_t m = 0; m < s.members; ++m) involvement[m] += 2.0 * std::fabs(w[m]);
      for (std::size_t k : nearest_samples(out, q, 6))
        for (std::size_t m = 0; m < s.members; ++m) involvement[m] += out.samples[k].weights[m];
      Vec3 at;
      Result<double> d = s.miss(w, q, at);
      if (!d) return d.error();
      double best = *d;
      if (Status st = s.gauss_newton(w, best, at, q, involved_members(involvement),
                                     s.options.extrapolation_bound);
          !st)
        return st.error();
      if (best <= s.reach_tolerance) {
        grid.extrapolated[index] = 1;
        grid.weights[index] = std::move(w);
      }
    }
  return Ok{};
}

// The run time's grid: each point's pruned weights, its kind, and where the
// joint lands with the weights kept (what the run time plays).
Status write_grid(const GridSolver& s, const GridSolution& grid, Parameterization& out) {
  const int g = s.g;
  out.space.first_point = 0;
  for (int j = 0; j < g; ++j) {
    for (int i = 0; i < g; ++i) {
      const std::size_t index = static_cast<std::size_t>(j * g + i);
      std::vector<float> w = prune_weights(grid.weights[index], s.options);
      rt::GridPoint point;
      point.kind = grid.reachable[index] ? 0 : grid.extrapolated[index] ? 2 : 1;
      Result<Vec3> r = reached_position(s.asset, s.fat_edge, w, s.space.joint, s.space.time);
      if (!r) return r.error();
      point.reached = rt::position_to_plane(s.space, *r);
      if (point.kind != 1 &&
          length(*r - rt::plane_to_position(s.space, s.grid_point(i, j))) > s.reach_tolerance)
        point.kind = 1;
      // Kind 2 only where a weight is negative (pruning may have removed it).
      if (point.kind == 2 && std::none_of(w.begin(), w.end(), [](float x) { return x < 0.0f; }))
        point.kind = 0;
      point.first = static_cast<std::int32_t>(out.grid_entries.size());
      for (std::size_t m = 0; m < w.size(); ++m)
        if (w[m] != 0.0f) out.grid_entries.push_back({static_cast<std::int32_t>(m), w[m]});
      point.count = static_cast<std::int16_t>(out.grid_entries.size() -
                                              static_cast<std::size_t>(point.first));
      out.grid_points.push_back(point);
    }
  }
  return Ok{};
}

// Cells: the run time mixes four corners bilinearly, and corners that each
// land right can still mix into a blend that lands elsewhere (they may
// reach their points by different members). A cell whose centre misses by
// more than 1.5 times the tolerance has its corners marked not reachable,
// so targets there are aimed at reachable points instead.
Status mark_cells_that_miss(const GridSolver& s, Parameterization& out) {
  const int g = s.g;
  std::vector<float> mix(s.members);
  std::vector<char> bad(static_cast<std::size_t>(g * g), 0);
  for (int j = 0; j + 1 < g; ++j)
    for (int i = 0; i + 1 < g; ++i) {
      const int corner[4] = {j * g + i, j * g + i + 1, (j + 1) * g + i, (j + 1) * g + i + 1};
      bool all = true;
      for (int c : corner) all = all && out.grid_points[static_cast<std::size_t>(c)].kind != 1;
      if (!all) continue;
      std::fill(mix.begin(), mix.end(), 0.0f);
      for (int c : corner) {
        const rt::GridPoint& gp = out.grid_points[static_cast<std::size_t>(c)];
        for (int k = 0; k < gp.count; ++k) {
          const rt::GridEntry& en = out.grid_entries[static_cast<std::size_t>(gp.first + k)];
          mix[static_cast<std::size_t>(en.member)] += 0.25f * en.weight;
        }
      }
      const rt::PlanePoint a = s.grid_point(i, j), b = s.grid_point(i + 1, j + 1);
      const rt::PlanePoint centre{0.5f * (a.a + b.a), 0.5f * (a.b + b.b)};
      Vec3 at;
      Result<double> d = s.miss(mix, centre, at);
      if (!d) return d.error();
      if (*d > 1.5 * s.reach_tolerance)
        for (int c : corner) bad[static_cast<std::size_t>(c)] = 1;
    }
  for (std::size_t k = 0; k < bad.size(); ++k)
    if (bad[k]) out.grid_points[k].kind = 1;
  return Ok{};
}

}  // namespace

// The stages, in the order of Shin & Oh section 4 (sample, plane,
// triangulate, grid) and then what this implementation adds (correction,
// extrapolation, cells).
Result<Parameterization> parameterize_edge(const rt::Asset& asset, int fat_edge,
                                           const ParameterizeOptions& options) {
  if (Status st = check_parameterize_request(asset, fat_edge, options); !st) return st.error();
  const rt::FatEdge& e = asset.fat_edges()[static_cast<std::size_t>(fat_edge)];
  Result<Choice> choice = choose_joint_and_time(asset, fat_edge, options.joint, options.time);
  if (!choice) return choice.error();
  Parameterization out;
  out.locomotion = choice->locomotion;
  out.automatic_joint = options.joint < 0;
  out.automatic_time = options.time < 0.0;
  rt::ParameterSpace& space = out.space;
  space.fat_edge = fat_edge;
  space.joint = choice->joint;
  space.time = choice->time;
  space.grid = options.grid;

  // Sample and play.
  for (std::vector<float>& w : sample_weights(e.member_count, options.samples, options.seed)) {
    Result<Vec3> p = reached_position(asset, fat_edge, w, space.joint, space.time);
    if (!p) return p.error();
    out.samples.push_back({std::move(w), *p, {}});
  }
  fit_plane(out);
  Delaunay dt;
  if (Status st = triangulate(dt, out); !st) return st.error();

  const GridSolver solver{
      asset,
      fat_edge,
      options,
      space,
      static_cast<std::size_t>(e.member_count),
      options.grid,
      options.refine_tolerance * asset.height(),
      std::max(options.refine_tolerance, options.reach_tolerance) * asset.height()};
  const std::size_t points = static_cast<std::size_t>(options.grid * options.grid);
  GridSolution grid{std::vector<std::vector<float>>(points), std::vector<char>(points, 0),
                    std::vector<char>(points, 0), std::vector<char>(points, 0)};
  if (Status st = solve_convex_grid(solver, dt, out, grid); !st) return st.error();
  if (options.extrapolate)
    if (Status st = extrapolate_grid(solver, out, grid); !st) return st.error();
  if (Status st = write_grid(solver, grid, out); !st) return st.error();
  if (options.refine_rounds > 0)
    if (Status st = mark_cells_that_miss(solver, out); !st) return st.error();
  return out;
}

void install_parameterization(rt::AssetData& a, const Parameterization& p) {
  // Rebuild the tables without the edge's old space, then append the new one.
  std::vector<rt::ParameterSpace> spaces;
  std::vector<rt::GridPoint> points;
  std::vector<rt::GridEntry> entries;
  std::vector<rt::PlanePoint> hull;
  auto append = [&](rt::ParameterSpace s, std::span<const rt::GridPoint> grid,
                    std::span<const rt::GridEntry> grid_entries,
                    std::span<const rt::PlanePoint> hull_points) {
    const auto entry_base = static_cast<std::int32_t>(entries.size());
    const std::int32_t old_entry_base = grid.empty() ? 0 : grid[0].first;
    s.first_point = static_cast<std::int32_t>(points.size());
    s.first_hull = static_cast<std::int32_t>(hull.size());
    std::int32_t last_entry = old_entry_base;
    for (rt::GridPoint gp : grid) {
      last_entry = std::max(last_entry, gp.first + gp.count);
      gp.first = gp.first - old_entry_base + entry_base;
      points.push_back(gp);
    }
    entries.insert(entries.end(), grid_entries.begin() + old_entry_base,
                   grid_entries.begin() + last_entry);
    hull.insert(hull.end(), hull_points.begin(), hull_points.end());
    spaces.push_back(s);
  };
  for (const rt::ParameterSpace& s : a.parameter_spaces) {
    if (s.fat_edge == p.space.fat_edge) continue;
    const auto g = static_cast<std::size_t>(s.grid) * static_cast<std::size_t>(s.grid);
    append(s, std::span(a.grid_points).subspan(static_cast<std::size_t>(s.first_point), g),
           a.grid_entries,
           std::span(a.hull).subspan(static_cast<std::size_t>(s.first_hull),
                                     static_cast<std::size_t>(s.hull_count)));
  }
  append(p.space, p.grid_points, p.grid_entries, p.hull);
  a.parameter_spaces = std::move(spaces);
  a.grid_points = std::move(points);
  a.grid_entries = std::move(entries);
  a.hull = std::move(hull);
}

Result<rt::Asset> with_parameterization(rt::Asset asset, const Parameterization& p,
                                        const std::string& name) {
  rt::AssetData data = std::move(asset).release();
  install_parameterization(data, p);
  return rt::Asset::build(std::move(data), name);
}

namespace {

// Whether p's grid cell has an extrapolated corner.
bool touches_extrapolation(const rt::Asset& asset, const rt::ParameterSpace& space,
                           rt::PlanePoint p) {
  float u, v;
  rt::plane_to_control(space, p, u, v);
  const int g = space.grid;
  const int i = std::min(static_cast<int>(0.5f * (u + 1.0f) * static_cast<float>(g - 1)), g - 2);
  const int j = std::min(static_cast<int>(0.5f * (v + 1.0f) * static_cast<float>(g - 1)), g - 2);
  const rt::GridPoint* grid = asset.grid_points().data() + space.first_point;
  return grid[j * g + i].kind == 2 || grid[j * g + i + 1].kind == 2 ||
         grid[(j + 1) * g + i].kind == 2 || grid[(j + 1) * g + i + 1].kind == 2;
}

ErrorStats stats(std::vector<double> errors) {
  ErrorStats s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  s.mean = std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size());
  s.max = *std::max_element(errors.begin(), errors.end());
  s.p95 = quantile(std::move(errors), 0.95);
  return s;
}

}  // namespace

Result<ParameterEvaluation> evaluate_parameterization(const rt::Asset& asset, int fat_edge,
                                                      int targets, std::uint64_t seed) {
  const rt::ParameterSpace* space = rt::find_parameter_space(asset, fat_edge);
  if (!space)
    return Error{"", 0, "fat edge " + std::to_string(fat_edge) + " has no parameter space",
                 ErrorCode::kInvalidArgument};
  if (targets < 1 || targets > 1000000)
    return Error{"", 0, "targets must be 1 to 1000000", ErrorCode::kInvalidArgument, "targets"};
  const rt::FatEdge& e = asset.fat_edges()[static_cast<std::size_t>(fat_edge)];
  std::vector<float> weights(static_cast<std::size_t>(e.member_count));
  const double h = asset.height();
  std::uint64_t state = seed;
  // Random plane points over the box grown by half its size each way.
  const float du = space->u_max - space->u_min, dv = space->v_max - space->v_min;
  std::vector<double> inside, extrapolated, to_target, to_clamped, outside_distance;
  const bool any_extrapolated =
      std::any_of(asset.grid_points().begin() + space->first_point,
                  asset.grid_points().begin() + space->first_point + space->grid * space->grid,
                  [](const rt::GridPoint& gp) { return gp.kind == 2; });
  for (int guard = 0;
       (static_cast<int>(inside.size()) < targets || static_cast<int>(to_target.size()) < targets ||
        (any_extrapolated && static_cast<int>(extrapolated.size()) < targets)) &&
       guard < 1000 * targets;
       ++guard) {
    const rt::PlanePoint p{space->u_min + static_cast<float>((uniform(state) * 2.0 - 0.5) * du),
                           space->v_min + static_cast<float>((uniform(state) * 2.0 - 0.5) * dv)};
    const bool is_inside = rt::is_reachable(asset, *space, p);
    const bool by_extrapolation = is_inside && touches_extrapolation(asset, *space, p);
    if (by_extrapolation) {
      if (static_cast<int>(extrapolated.size()) >= targets) continue;
    } else if (is_inside ? static_cast<int>(inside.size()) >= targets
                         : static_cast<int>(to_target.size()) >= targets) {
      continue;
    }
    float u, v, distance;
    rt::PlanePoint q;
    rt::aim(asset, *space, p, u, v, q, distance);
    rt::control_weights(asset, *space, u, v, weights);
    Result<Vec3> reached = reached_position(asset, fat_edge, weights, space->joint, space->time);
    if (!reached) return reached.error();
    const double err_target = length(*reached - rt::plane_to_position(*space, p)) / h;
    if (by_extrapolation) {
      extrapolated.push_back(err_target);
    } else if (is_inside) {
      inside.push_back(err_target);
    } else {
      to_target.push_back(err_target);
      to_clamped.push_back(length(*reached - rt::plane_to_position(*space, q)) / h);
      outside_distance.push_back(distance / h);
    }
  }
  // Targets reached by blends.
  std::vector<double> blended;
  for (int guard = 0; static_cast<int>(blended.size()) < targets && guard < 100 * targets;
       ++guard) {
    const std::vector<float> mix =
        sample_weights(e.member_count, e.member_count + 1, next_random(state)).back();
    Result<Vec3> target = reached_position(asset, fat_edge, mix, space->joint, space->time);
    if (!target) return target.error();
    const rt::PlanePoint p = rt::position_to_plane(*space, *target);
    if (!rt::is_reachable(asset, *space, p)) continue;
    float u, v;
    rt::plane_to_control(*space, p, u, v);
    rt::control_weights(asset, *space, u, v, weights);
    Result<Vec3> reached = reached_position(asset, fat_edge, weights, space->joint, space->time);
    if (!reached) return reached.error();
    blended.push_back(length(*reached - *target) / h);
  }
  ParameterEvaluation r;
  r.blended = stats(blended);
  r.inside = stats(inside);
  r.extrapolated = stats(extrapolated);
  r.outside_to_target = stats(to_target);
  r.outside_to_clamped = stats(to_clamped);
  r.outside_distance_mean = stats(outside_distance).mean;
  int reachable_points = 0;
  for (int k = 0; k < space->grid * space->grid; ++k)
    reachable_points +=
        asset.grid_points()[static_cast<std::size_t>(space->first_point + k)].kind == 0;
  r.reachable_grid_points = reachable_points;
  return r;
}

}  // namespace fg
