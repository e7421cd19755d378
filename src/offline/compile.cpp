#include "fatgraph/offline/compile.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/core/transform.h"
#include "fatgraph/io/resample.h"
#include "fatgraph/offline/dtw.h"
#include "fatgraph/offline/feet.h"
#include "fatgraph/offline/foot_contacts.h"
#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/offline/parameterize.h"
#include "fatgraph/offline/registration_curve.h"

namespace fg {

Result<rt::Asset> compile_loaded_project(const Project& project, const std::string& file,
                                         const CompileOptions& options, CompileReport* report,
                                         const std::function<void(double)>& import_progress) {
  auto clips = import_project_clips(project, import_progress);
  if (!clips) return clips.error();
  auto features = build_project_features(project, *clips);
  if (!features) return features.error();
  auto asset = compile_project(project, *clips, *features, options, report);
  if (!asset) {
    Error e = asset.error();
    if (e.file.empty()) e.file = file;
    return e;
  }
  return asset;
}

namespace {

constexpr float kPi = 3.14159265358979f;

float wrap_angle(float a) {
  while (a > kPi) a -= 2.0f * kPi;
  while (a <= -kPi) a += 2.0f * kPi;
  return a;
}

Quat yaw_rotation(float angle) {
  return {std::cos(0.5f * angle), 0.0f, std::sin(0.5f * angle), 0.0f};
}

// The joints from a foot end site's joint up to, not including, `stop`.
std::vector<int> chain_up(const Skeleton& s, int joint, int stop) {
  std::vector<int> chain;
  for (int j = joint; j >= 0 && j != stop; j = s.parents[static_cast<std::size_t>(j)])
    chain.push_back(j);
  return chain;
}

// The root's mean direction of travel in its own frame (perpendicular to
// `up`), weighted by speed over the frames that move faster than 0.3 m/s,
// when that direction is consistent (the mean over the mean length at
// least kConsistentTravel); else the zero vector.
constexpr double kConsistentTravel = 0.8;
Vec3 travel_axis(const std::vector<Motion>& clips, Vec3 up) {
  double sx = 0.0, sy = 0.0, sz = 0.0, total = 0.0;
  for (const Motion& m : clips) {
    const double fps = m.frame_time > 0.0 ? m.fps() : 30.0;
    for (int f = 0; f + 1 < m.frame_count; ++f) {
      Vec3 v = m.root_translation(f + 1) - m.root_translation(f);
      v.y = 0.0f;
      if (length(v) * fps < 0.3) continue;
      Vec3 local = rotate(conjugate(m.frame_rotations(f)[0]), v);
      local = local - up * dot(local, up);
      sx += local.x;
      sy += local.y;
      sz += local.z;
      total += length(local);
    }
  }
  const Vec3 mean{static_cast<float>(sx), static_cast<float>(sy), static_cast<float>(sz)};
  if (!(total > 0.0) || length(mean) < kConsistentTravel * total) return {};
  return normalize(mean);
}

// The heading axis in the root's own frame: the direction the body faces,
// perpendicular to the root's mean up direction. Its floor projection in
// the world is the heading (+Z of every segment's start frame), so a walk
// goes along +Z and "forward" on a stick is forward on every skeleton.
//
// The facing is found from the legs: the mean line from the right leg's
// joints to the left leg's, in the root's frame over the clips' frames,
// turned about the up direction (left to right across the body, facing =
// left-right line x up). A root's local axes say nothing about facing (the
// SNU skeletons' rest pose lies along X, so their root Z points to the
// side). Without two named feet: the root axis closest to its local Z
// (else X), perpendicular to up.
Vec3 heading_axis(const std::vector<Motion>& clips) {
  double ux = 0.0, uy = 0.0, uz = 0.0;
  for (const Motion& m : clips)
    for (int f = 0; f < m.frame_count; ++f) {
      const Vec3 up = rotate(conjugate(m.frame_rotations(f)[0]), Vec3{0.0f, 1.0f, 0.0f});
      ux += up.x;
      uy += up.y;
      uz += up.z;
    }
  const Vec3 up =
      normalize(Vec3{static_cast<float>(ux), static_cast<float>(uy), static_cast<float>(uz)});
  const Skeleton& skel = clips.front().skeleton;
  const FeetEndSites feet = find_feet(skel);
  if (!feet.left.empty() && !feet.right.empty()) {
    const int left_foot = skel.end_sites[static_cast<std::size_t>(feet.left.front())].joint;
    const int right_foot = skel.end_sites[static_cast<std::size_t>(feet.right.front())].joint;
    // The legs below their last common joint, paired from the top.
    std::vector<int> to_root = chain_up(skel, left_foot, -1);
    int common = -1;
    for (int j = right_foot; j >= 0 && common < 0; j = skel.parents[static_cast<std::size_t>(j)])
      if (std::find(to_root.begin(), to_root.end(), j) != to_root.end()) common = j;
    std::vector<int> left = chain_up(skel, left_foot, common);
    std::vector<int> right = chain_up(skel, right_foot, common);
    std::reverse(left.begin(), left.end());
    std::reverse(right.begin(), right.end());
    const std::size_t pairs = std::min(left.size(), right.size());
    double lx = 0.0, ly = 0.0, lz = 0.0;
    std::vector<Transform> globals(static_cast<std::size_t>(skel.joint_count()));
    for (const Motion& m : clips) {
      if (m.skeleton.joint_count() != skel.joint_count()) continue;
      const int step = std::max(1, m.frame_count / 200);  // a few hundred frames a clip
      for (int f = 0; f < m.frame_count; f += step) {
        forward_kinematics(m, f, globals);
        const Transform& root = globals[0];
        for (std::size_t k = 0; k < pairs; ++k) {
          const Vec3 d = globals[static_cast<std::size_t>(left[k])].translation -
                         globals[static_cast<std::size_t>(right[k])].translation;
          const Vec3 local = rotate(conjugate(root.rotation), d);
          lx += local.x;
          ly += local.y;
          lz += local.z;
        }
      }
    }
    Vec3 lateral{static_cast<float>(lx), static_cast<float>(ly), static_cast<float>(lz)};
    lateral = lateral - up * dot(lateral, up);
    if (pairs > 0 && length(lateral) > 1e-6f) {
      const Vec3 legs = normalize(cross(lateral, up));
      // A corpus that mostly travels one way relative to the body (walks)
      // faces where it goes: the legs' line can be off by tens of degrees
      // (CMU 16's retargets walked 18° to the side of it).
      const Vec3 travel = travel_axis(clips, up);
      return length(travel) > 0.0f && dot(travel, legs) > std::cos(0.25f * 3.14159265f) ? travel
                                                                                        : legs;
    }
  }
  for (Vec3 axis : {Vec3{0.0f, 0.0f, 1.0f}, Vec3{1.0f, 0.0f, 0.0f}}) {
    const Vec3 a = axis - up * dot(axis, up);
    if (length(a) > 0.3f) return normalize(a);
  }
  return {0.0f, 0.0f, 1.0f};
}

float heading_of(Quat root, Vec3 axis) {
  const Vec3 f = rotate(root, axis);
  return std::atan2(f.x, f.z);
}

// Each frame's heading in a clip: its facing (heading_of), unwrapped over
// the clip and smoothed by a centred Gaussian of `sigma_frames` (weights
// renormalised at the clip's ends; 0 = unsmoothed).
std::vector<float> clip_headings(const Motion& clip, Vec3 axis, double sigma_frames) {
  const int n = clip.frame_count;
  std::vector<double> raw(static_cast<std::size_t>(n));
  float previous = 0.0f;
  double unwrapped = 0.0;
  for (int f = 0; f < n; ++f) {
    const float h = heading_of(clip.frame_rotations(f)[0], axis);
    unwrapped = f == 0 ? h : unwrapped + wrap_angle(h - previous);
    previous = h;
    raw[static_cast<std::size_t>(f)] = unwrapped;
  }
  std::vector<float> out(static_cast<std::size_t>(n));
  if (!(sigma_frames > 0.0)) {
    for (int f = 0; f < n; ++f) out[static_cast<std::size_t>(f)] = static_cast<float>(raw[f]);
    return out;
  }
  const int reach = static_cast<int>(std::ceil(3.0 * sigma_frames));
  std::vector<double> kernel(static_cast<std::size_t>(reach) + 1);
  for (int k = 0; k <= reach; ++k)
    kernel[static_cast<std::size_t>(k)] = std::exp(-0.5 * (k / sigma_frames) * (k / sigma_frames));
  for (int f = 0; f < n; ++f) {
    double sum = 0.0, weight = 0.0;
    for (int t = std::max(0, f - reach); t <= std::min(n - 1, f + reach); ++t) {
      const double w = kernel[static_cast<std::size_t>(std::abs(t - f))];
      sum += w * raw[static_cast<std::size_t>(t)];
      weight += w;
    }
    out[static_cast<std::size_t>(f)] = static_cast<float>(sum / weight);
  }
  return out;
}

// The parameter spaces the project's settings ask for (asset fat edges of
// two members or more), measured on `asset` and returned in an asset that
// holds them.
Result<rt::Asset> build_parameter_spaces(const Project& project, double ratio, CompileReport& rep,
                                         rt::Asset asset) {
  const ParameterSettings& settings = project.parameterization;
  if (Status s =
          validate_parameter_settings(settings, static_cast<int>(project.graph.fat_edges.size()));
      !s)
    return s.error();
  std::vector<Parameterization> spaces;
  for (std::size_t k = 0; k < project.graph.fat_edges.size(); ++k) {
    const int a = rep.fat_edge_index[k];
    if (a < 0 || asset.fat_edges()[static_cast<std::size_t>(a)].member_count < 2) continue;
    const EdgeParameterSettings* given = find_edge_settings(settings, static_cast<int>(k));
    if (given ? !given->enabled : !settings.automatic) continue;
    const EdgeParameterSettings s = given ? *given : EdgeParameterSettings{};
    const std::string where = "parameterization of fat edge " + std::to_string(k);
    ParameterizeOptions o;
    o.samples = s.samples;
    o.grid = s.grid;
    o.seed = s.seed;
    o.extrapolate = s.extrapolate;
    o.extrapolation_bound = s.extrapolation_bound;
    if (!s.joint.empty()) {
      const std::optional<int> j = asset.skeleton().find(s.joint);
      if (!j)
        return Error{"", 0, where + ": the skeleton has no joint \"" + s.joint + "\"",
                     ErrorCode::kNotFound, "joint"};
      o.joint = *j;
    }
    if (s.time >= 0.0) o.time = s.time * ratio;
    Result<Parameterization> p = parameterize_edge(asset, a, o);
    if (!p)
      return with_code(Error{"", 0, where + ": " + p.error().message}, p.error().code,
                       p.error().field);
    rep.spaces.push_back(
        {a, p->space.joint, p->space.time, p->locomotion, p->space.residual / asset.height()});
    spaces.push_back(std::move(*p));
  }
  if (spaces.empty()) return asset;
  rt::AssetData data = std::move(asset).release();
  for (const Parameterization& p : spaces) install_parameterization(data, p);
  return rt::Asset::build(std::move(data), "compile");
}

// The asset's legs and, per frame, their contact labels
// (offline/foot_contacts.h), labelled on each whole take at the project's
// rate and read at each segment frame's source time.
void label_asset_contacts(const std::vector<Motion>& clips, double ratio, rt::AssetData& asset) {
  asset.legs = find_legs(clips, asset.height);
  const std::size_t legs = asset.legs.size();
  asset.contacts.assign(static_cast<std::size_t>(asset.frame_count()) * legs, 0);
  if (legs == 0) return;
  std::vector<std::vector<std::uint8_t>> labels(clips.size() * legs);
  std::vector<Vec3> positions;
  std::vector<Transform> scratch;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const Motion& m = clips[c];
    positions.resize(static_cast<std::size_t>(m.frame_count) *
                     static_cast<std::size_t>(m.joint_count()));
    scratch.resize(static_cast<std::size_t>(m.joint_count()));
    global_positions(m, positions, scratch);
    for (std::size_t l = 0; l < legs; ++l)
      labels[c * legs + l] = label_contacts(m, positions, asset.legs[l], asset.height);
  }
  for (const rt::Segment& seg : asset.segments)
    for (int f = 0; f < seg.frame_count; ++f) {
      const auto c = static_cast<std::size_t>(seg.clip);
      for (std::size_t l = 0; l < legs; ++l) {
        const std::vector<std::uint8_t>& label = labels[c * legs + l];
        if (label.empty()) continue;
        const long source = std::clamp<long>(std::lround((seg.source_first + f) / ratio), 0,
                                             static_cast<long>(label.size()) - 1);
        asset.contacts[static_cast<std::size_t>(seg.first_frame + f) * legs + l] =
            label[static_cast<std::size_t>(source)];
      }
    }
}

// The hubs of the largest strongly connected part of the hub graph (the
// part holding the most fat-edge members): a character there can always
// leave the hub it reaches. `component` gets each hub's part; the kept
// part's index comes back, or an error when no fat edge lies on a cycle.
Result<int> largest_loop(const FatGraph& g, std::vector<int>& component) {
  const int hubs = static_cast<int>(g.hubs.size());
  std::vector<std::pair<int, int>> arcs;
  for (const FatEdge& e : g.fat_edges) arcs.emplace_back(e.from, e.to);
  component = strongly_connected_components(hubs, arcs);
  const int components = hubs == 0 ? 0 : *std::max_element(component.begin(), component.end()) + 1;
  std::vector<long> held(static_cast<std::size_t>(components), 0);
  for (const FatEdge& e : g.fat_edges)
    if (component[static_cast<std::size_t>(e.from)] == component[static_cast<std::size_t>(e.to)])
      held[static_cast<std::size_t>(component[static_cast<std::size_t>(e.from)])] +=
          static_cast<long>(e.members.size());
  const int keep =
      components == 0 ? -1
                      : static_cast<int>(std::max_element(held.begin(), held.end()) - held.begin());
  if (keep < 0 || held[static_cast<std::size_t>(keep)] == 0)
    return Error{"", 0,
                 "no fat edge lies on a cycle of hubs: a character would reach a hub it cannot "
                 "leave (add matches or lower the thresholds so that edges return to a hub)"};
  return keep;
}

// Appends one segment's frames to the asset: root samples in the segment's
// start frame (its +Z the heading there), and every joint's rotation in the
// asset's frame-major structure-of-arrays layout (the root's with its
// heading removed), each in the hemisphere of the frame before.
// `headings[f]`: the smoothed heading at segment frame f.
void append_segment_frames(const Motion& seg, const std::vector<float>& headings,
                           rt::AssetData& asset) {
  const int joints = asset.joint_count();
  const auto stride = static_cast<std::size_t>(asset.joint_stride());
  const Vec3 p0 = seg.root_translation(0);
  const float h0 = headings[0];
  // The start frame's +Z is the heading (atan2(x, z) convention).
  const float c0 = std::cos(h0), s0 = std::sin(h0);
  for (int f = 0; f < seg.frame_count; ++f) {
    const Quat q = seg.frame_rotations(f)[0];
    const Vec3 p = seg.root_translation(f);
    const float h = headings[static_cast<std::size_t>(f)];
    const float unwrapped = h - h0;
    rt::RootSample r;
    const float dx = p.x - p0.x, dz = p.z - p0.z;
    r.x = c0 * dx - s0 * dz;
    r.z = s0 * dx + c0 * dz;
    r.heading = unwrapped;
    r.height = p.y;
    r.cos_heading = std::cos(unwrapped);
    r.sin_heading = std::sin(unwrapped);
    asset.roots.push_back(r);
    const auto rot = seg.frame_rotations(f);
    const std::size_t base = asset.rotations.size();
    asset.rotations.resize(base + 4 * stride, 0.0f);
    for (std::size_t j = 0; j < stride; ++j) {
      Quat v = j == 0                                 ? normalize(yaw_rotation(-h) * q)
               : j < static_cast<std::size_t>(joints) ? normalize(rot[j])
                                                      : quat_identity();
      // Same hemisphere as the previous frame, so that the run time can
      // interpolate between frames without a sign test.
      if (f > 0) {
        const float* prev = asset.rotations.data() + base - 4 * stride;
        const Quat before{prev[j], prev[stride + j], prev[2 * stride + j], prev[3 * stride + j]};
        if (dot(v, before) < 0.0f) v = -v;
      }
      float* dst = asset.rotations.data() + base;
      dst[j] = v.w;
      dst[stride + j] = v.x;
      dst[2 * stride + j] = v.y;
      dst[3 * stride + j] = v.z;
    }
  }
}

// What every fat edge's compile shares: the project, its clips (on the
// character skeleton), the features, the rates and the smoothed headings.
struct EdgeCompiler {
  const Project& project;
  const std::vector<Motion>& clips;
  const PoseFeatures& features;
  const CompileOptions& options;
  double fps = 0.0, ratio = 1.0;               // asset rate, asset over project rate
  std::vector<std::vector<float>> headings{};  // per clip, per clip frame
  std::vector<int> clip_first{};               // global frame of each clip's first
  DtwOptions dtw_options{};
  std::size_t done = 0, total = 0;  // members, for the progress

  // The clip's smoothed heading at a segment frame (between clip frames
  // where the segment was resampled).
  float heading_at(int clip, int local_first, int f) const {
    const std::vector<float>& h = headings[static_cast<std::size_t>(clip)];
    const double t = std::clamp(local_first + f / ratio, 0.0, static_cast<double>(h.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(t), h.size() - 1);
    const std::size_t next = std::min(i + 1, h.size() - 1);
    const auto u = static_cast<float>(t - static_cast<double>(i));
    return h[i] + u * (h[next] - h[i]);
  }

  // Fat edge `e` into the asset: its member segments (resampled if asked),
  // their registration-curve time maps onto the reference (the longest
  // member, first of equals), and the edge itself, listed at its hub.
  Status append_fat_edge(const FatEdge& e, int from_hub, int to_hub, rt::AssetData& asset) {
    const FatGraph& g = project.graph;
    rt::FatEdge out;
    out.from_hub = from_hub;
    out.to_hub = to_hub;
    out.first_member = static_cast<std::int32_t>(asset.members.size());
    out.member_count = static_cast<std::int32_t>(e.members.size());
    out.name = e.name.empty() ? "edge" + std::to_string(asset.fat_edges.size()) : e.name;
    int ref = 0;
    for (std::size_t i = 1; i < e.members.size(); ++i) {
      const Edge& a = g.edges[static_cast<std::size_t>(e.members[i])];
      const Edge& b = g.edges[static_cast<std::size_t>(e.members[static_cast<std::size_t>(ref)])];
      if (a.end - a.first > b.end - b.first) ref = static_cast<int>(i);
    }
    out.reference = ref;
    const Edge& ref_edge =
        g.edges[static_cast<std::size_t>(e.members[static_cast<std::size_t>(ref)])];
    std::vector<int> member_segments;
    for (int edge_index : e.members) {
      const Edge& edge = g.edges[static_cast<std::size_t>(edge_index)];
      const Motion& clip = clips[static_cast<std::size_t>(edge.clip)];
      const int local_first = edge.first - clip_first[static_cast<std::size_t>(edge.clip)];
      const int local_end = edge.end - clip_first[static_cast<std::size_t>(edge.clip)];
      Motion seg = slice_frames(clip, local_first, local_end);
      if (ratio != 1.0) seg = resample(seg, fps);
      if (seg.frame_count < 2)
        return Error{"", 0,
                     "a segment of fat edge '" + out.name + "' is shorter than two frames at " +
                         std::to_string(fps) + " fps"};
      rt::Segment s;
      s.first_frame = static_cast<std::int32_t>(asset.roots.size());
      s.frame_count = seg.frame_count;
      s.clip = edge.clip;
      s.source_first = static_cast<std::int32_t>(std::lround(local_first * ratio));
      std::vector<float> seg_headings(static_cast<std::size_t>(seg.frame_count));
      for (int f = 0; f < seg.frame_count; ++f)
        seg_headings[static_cast<std::size_t>(f)] = heading_at(edge.clip, local_first, f);
      append_segment_frames(seg, seg_headings, asset);
      member_segments.push_back(static_cast<int>(asset.segments.size()));
      asset.segments.push_back(s);
    }
    const int ref_frames =
        asset.segments[static_cast<std::size_t>(member_segments[static_cast<std::size_t>(ref)])]
            .frame_count;
    for (std::size_t i = 0; i < e.members.size(); ++i) {
      const Edge& edge = g.edges[static_cast<std::size_t>(e.members[i])];
      const int seg_frames =
          asset.segments[static_cast<std::size_t>(member_segments[i])].frame_count;
      TimeMap map;
      if (static_cast<int>(i) == ref) {
        // The identity from the first frame to the last (end - 1).
        map.a = {0.0, static_cast<double>(ref_edge.end - 1 - ref_edge.first)};
        map.b = map.a;
      } else {
        auto d = dtw(features, ref_edge.first, ref_edge.end, edge.first, edge.end, dtw_options);
        if (!d) return d.error();
        map = std::move(d->map);
      }
      rt::Member m;
      m.segment = member_segments[i];
      m.time_map_first = static_cast<std::int32_t>(asset.time_maps.size());
      // Smooth, monotone and slope-limited (registration_curve.h): the
      // DTW staircase itself would make blends run faster than their members.
      const std::vector<float> dense =
          fit_registration_curve(map, ref_frames, seg_frames, ratio, fps);
      asset.time_maps.insert(asset.time_maps.end(), dense.begin(), dense.end());
      asset.members.push_back(m);
      if (options.progress)
        options.progress(static_cast<double>(++done) / static_cast<double>(total));
    }
    asset.hubs[static_cast<std::size_t>(out.from_hub)].out_edges.push_back(
        static_cast<std::int32_t>(asset.fat_edges.size()));
    asset.fat_edges.push_back(std::move(out));
    return Ok{};
  }
};

}  // namespace

Result<rt::Asset> compile_project(const Project& project, const std::vector<Motion>& source_clips,
                                  const PoseFeatures& features, const CompileOptions& options,
                                  CompileReport* report) {
  // Play on one skeleton: clips not on the character skeleton yet (other
  // performers, a static root above the hips) are mapped onto it, a copy
  // only when one needs it; clips from import_project_clips() already are.
  std::vector<Motion> mapped;
  if (!source_clips.empty()) {
    auto character = project_character_skeleton(project, source_clips.front());
    if (!character) return character.error();
    const bool all_on = std::all_of(source_clips.begin(), source_clips.end(),
                                    [&](const Motion& m) { return is_on_skeleton(m, *character); });
    if (!all_on) {
      mapped = source_clips;
      if (auto reports = map_project_clips(project, mapped); !reports) return reports.error();
    }
  }
  const std::vector<Motion>& clips = mapped.empty() ? source_clips : mapped;
  const std::string file = "compile";
  auto fail = [&](std::string message) -> Result<rt::Asset> {
    return Error{"", 0, std::move(message)};
  };
  const FatGraph& g = project.graph;
  if (clips.empty() || clips.size() != project.clips.size())
    return fail("the project's clips are not imported");
  if (g.fat_edges.empty()) return fail("the project has no fat edge to compile (build it first)");
  const double fps = options.fps.value_or(project.fps);
  if (!(std::isfinite(fps) && fps >= kMinAssetFps && fps <= kMaxAssetFps))
    return Error{"", 0,
                 "the asset rate must be between " +
                     std::to_string(static_cast<int>(kMinAssetFps)) + " and " +
                     std::to_string(static_cast<int>(kMaxAssetFps)) + " fps",
                 ErrorCode::kInvalidArgument, "fps"};
  if (!(options.heading_smoothing >= 0.0 && options.heading_smoothing <= kMaxHeadingSmoothing))
    return Error{"", 0,
                 "the heading smoothing must be between 0 and " +
                     std::to_string(static_cast<int>(kMaxHeadingSmoothing)) + " seconds",
                 ErrorCode::kInvalidArgument, "heading_smoothing"};

  std::vector<int> component;
  Result<int> keep = largest_loop(g, component);
  if (!keep) return keep.error();
  auto kept = [&](int hub) { return component[static_cast<std::size_t>(hub)] == *keep; };

  CompileReport rep;
  const int hubs = static_cast<int>(g.hubs.size());
  rep.hub_index.assign(static_cast<std::size_t>(hubs), -1);
  rep.fat_edge_index.assign(g.fat_edges.size(), -1);
  rt::AssetData asset;
  for (int h = 0; h < hubs; ++h) {
    if (!kept(h)) {
      ++rep.hubs_dropped;
      continue;
    }
    rep.hub_index[static_cast<std::size_t>(h)] = static_cast<int>(asset.hubs.size());
    rt::Hub hub;
    hub.name = "hub" + std::to_string(asset.hubs.size()) + " (" +
               format_frame_ref(project, g.hubs[static_cast<std::size_t>(h)].base) + ")";
    asset.hubs.push_back(std::move(hub));
  }
  asset.skeleton = clips[0].skeleton;
  asset.fps = fps;
  for (const ProjectClip& c : project.clips) asset.clip_names.push_back(clip_name(c));

  EdgeCompiler compiler{project, clips, features, options};
  compiler.fps = fps;
  compiler.ratio = fps / project.fps;
  const Vec3 axis = heading_axis(clips);
  rep.heading_axis = axis;
  for (const Motion& clip : clips)
    compiler.headings.push_back(clip_headings(clip, axis, options.heading_smoothing * project.fps));
  compiler.clip_first = clip_first_frames(project);
  compiler.dtw_options.want_path = true;
  compiler.dtw_options.run.threads = 1;

  // Segments: one per member edge of a fat edge inside the kept part.
  std::vector<int> inside;
  for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
    const FatEdge& e = g.fat_edges[k];
    if (!kept(e.from) || !kept(e.to)) {
      ++rep.fat_edges_dropped;
      rep.segments_dropped += static_cast<int>(e.members.size());
      continue;
    }
    inside.push_back(static_cast<int>(k));
    compiler.total += e.members.size();
  }
  for (int k : inside) {
    const FatEdge& e = g.fat_edges[static_cast<std::size_t>(k)];
    rep.fat_edge_index[static_cast<std::size_t>(k)] = static_cast<int>(asset.fat_edges.size());
    if (Status s = compiler.append_fat_edge(e, rep.hub_index[static_cast<std::size_t>(e.from)],
                                            rep.hub_index[static_cast<std::size_t>(e.to)], asset);
        !s)
      return s.error();
  }
  // Largest first: the default continuation at each hub.
  for (rt::Hub& h : asset.hubs)
    std::stable_sort(h.out_edges.begin(), h.out_edges.end(), [&](int a, int b) {
      return asset.fat_edges[static_cast<std::size_t>(a)].member_count >
             asset.fat_edges[static_cast<std::size_t>(b)].member_count;
    });
  rep.segments = static_cast<int>(asset.segments.size());
  rep.frames = asset.frame_count();
  asset.height = static_cast<float>(project.height ? *project.height : measure_height(clips[0]));
  label_asset_contacts(clips, compiler.ratio, asset);
  Result<rt::Asset> built = rt::Asset::build(std::move(asset), file);
  if (built && options.parameterize)
    built = build_parameter_spaces(project, compiler.ratio, rep, std::move(*built));
  if (built && report) *report = std::move(rep);
  return built;
}

}  // namespace fg
