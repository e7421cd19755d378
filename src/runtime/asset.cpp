#include "fatgraph/runtime/asset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>
#include <vector>

namespace fg::rt {

int AssetData::max_members() const {
  int m = 0;
  for (const FatEdge& e : fat_edges) m = std::max(m, static_cast<int>(e.member_count));
  return m;
}

int AssetData::find_fat_edge(std::string_view name_or_index) const {
  for (std::size_t k = 0; k < fat_edges.size(); ++k)
    if (!fat_edges[k].name.empty() && fat_edges[k].name == name_or_index)
      return static_cast<int>(k);
  int index = -1;
  const char* end = name_or_index.data() + name_or_index.size();
  auto [ptr, ec] = std::from_chars(name_or_index.data(), end, index);
  if (ec != std::errc{} || ptr != end || index < 0 || index >= static_cast<int>(fat_edges.size()))
    return -1;
  return index;
}

namespace {

bool finite(float v) { return std::isfinite(v); }
bool unit(Quat q) {
  const float n = dot(q, q);
  return std::isfinite(n) && std::fabs(n - 1.0f) < 2e-3f;
}

bool finite(Vec3 v) { return is_finite(v); }
bool unit_vector(Vec3 v) { return finite(v) && std::fabs(dot(v, v) - 1.0f) < 1e-3f; }

Status validate_parameter_spaces(const AssetData& a, const std::string& file) {
  auto fail = [&](std::size_t s, const std::string& message) -> Status {
    return Error{file, 0, "parameter space " + std::to_string(s) + ": " + message};
  };
  std::vector<char> seen(a.fat_edges.size(), 0);
  for (std::size_t s = 0; s < a.parameter_spaces.size(); ++s) {
    const ParameterSpace& p = a.parameter_spaces[s];
    if (p.fat_edge < 0 || p.fat_edge >= static_cast<int>(a.fat_edges.size()))
      return fail(s, "names no fat edge");
    if (seen[static_cast<std::size_t>(p.fat_edge)]++) return fail(s, "a second one for its edge");
    const FatEdge& e = a.fat_edges[static_cast<std::size_t>(p.fat_edge)];
    if (p.joint < 0 || p.joint >= a.joint_count()) return fail(s, "names no joint");
    const int ref_frames = a.reference_segment(p.fat_edge).frame_count;
    if (!(p.time >= 0.0f && p.time <= static_cast<float>(ref_frames - 1)))
      return fail(s, "its time lies outside the reference timeline");
    if (p.grid < kMinGrid || p.grid > kMaxGrid)
      return fail(
          s, "grid size outside " + std::to_string(kMinGrid) + ".." + std::to_string(kMaxGrid));
    if (!finite(p.origin) || !unit_vector(p.axis_u) || !unit_vector(p.axis_v) ||
        !unit_vector(p.normal) || std::fabs(dot(p.axis_u, p.axis_v)) > 1e-3f ||
        std::fabs(dot(p.axis_u, p.normal)) > 1e-3f || std::fabs(dot(p.axis_v, p.normal)) > 1e-3f)
      return fail(s, "the plane's axes are not orthonormal");
    if (!finite(p.u_min) || !finite(p.u_max) || !finite(p.v_min) || !finite(p.v_max) ||
        !(p.u_min <= p.u_max) || !(p.v_min <= p.v_max) || !finite(p.residual) ||
        p.residual < 0.0f || p.u_max - p.u_min > 1000.0f || p.v_max - p.v_min > 1000.0f)
      return fail(s, "the grid's box or the residual is not finite");
    const std::int64_t points = static_cast<std::int64_t>(p.grid) * p.grid;
    if (p.first_point < 0 ||
        p.first_point + points > static_cast<std::int64_t>(a.grid_points.size()))
      return fail(s, "its grid lies outside the grid table");
    if (p.hull_count < 1 || p.hull_count > kMaxHullPoints || p.first_hull < 0 ||
        static_cast<std::int64_t>(p.first_hull) + p.hull_count >
            static_cast<std::int64_t>(a.hull.size()))
      return fail(s, "its hull lies outside the hull table");
    for (int h = 0; h < p.hull_count; ++h) {
      const PlanePoint q = a.hull[static_cast<std::size_t>(p.first_hull + h)];
      if (!finite(q.a) || !finite(q.b)) return fail(s, "a hull point is not finite");
    }
    for (std::int64_t g = 0; g < points; ++g) {
      const GridPoint& gp = a.grid_points[static_cast<std::size_t>(p.first_point + g)];
      if (gp.count < 1 || gp.count > kMaxGridEntries || gp.first < 0 ||
          static_cast<std::int64_t>(gp.first) + gp.count >
              static_cast<std::int64_t>(a.grid_entries.size()) ||
          gp.kind < 0 || gp.kind > 2 || !finite(gp.reached.a) || !finite(gp.reached.b))
        return fail(s, "grid point " + std::to_string(g) + " is out of range");
      double sum = 0.0;
      // Down to -1: the most negative weight a character plays
      // (CharacterOptions::max_negative_weight <= 1, parameterize.cpp's player).
      for (int k = 0; k < gp.count; ++k) {
        const GridEntry& entry = a.grid_entries[static_cast<std::size_t>(gp.first + k)];
        if (entry.member < 0 || entry.member >= e.member_count || !finite(entry.weight) ||
            entry.weight == 0.0f || entry.weight < -1.0f || entry.weight > 3.0f)
          return fail(s, "grid point " + std::to_string(g) + " has a bad weight");
        sum += entry.weight;
      }
      if (std::fabs(sum - 1.0) > 1e-3)
        return fail(s, "grid point " + std::to_string(g) + "'s weights do not sum to 1");
    }
  }
  return Ok{};
}

// Legs and their contact bytes (see Leg).
Status validate_legs(const AssetData& a, const std::string& file) {
  auto fail = [&](std::string message) -> Status { return Error{file, 0, std::move(message)}; };
  if (a.legs.size() > static_cast<std::size_t>(kMaxLegs))
    return fail("more than " + std::to_string(kMaxLegs) + " legs");
  const int joints = a.joint_count();
  // Whether `above` is a strict ancestor of `below` (the parent chain is
  // acyclic: validate_skeleton checked it).
  auto descends = [&](int above, int below) {
    for (int j = a.skeleton.parents[static_cast<std::size_t>(below)]; j >= 0;
         j = a.skeleton.parents[static_cast<std::size_t>(j)])
      if (j == above) return true;
    return false;
  };
  for (std::size_t l = 0; l < a.legs.size(); ++l) {
    const Leg& g = a.legs[l];
    for (int j : {g.hip, g.knee, g.ankle, g.contact})
      if (j < 0 || j >= joints) return fail("leg " + std::to_string(l) + " names no joint");
    if (!descends(g.hip, g.knee) || !descends(g.knee, g.ankle) ||
        (g.contact != g.ankle && !descends(g.ankle, g.contact)))
      return fail("leg " + std::to_string(l) +
                  ": its hip, knee, ankle and contact joints do not descend from each other");
    if (!unit_vector(g.hinge))
      return fail("leg " + std::to_string(l) + ": its knee hinge is not a unit vector");
  }
  const auto expected = a.roots.size() * a.legs.size();
  if (a.contacts.size() != expected)
    return fail("contacts hold " + std::to_string(a.contacts.size()) + " bytes, expected " +
                std::to_string(expected) + " (frames times legs)");
  for (std::uint8_t c : a.contacts)
    if (c > 1) return fail("a foot contact is neither 0 nor 1");
  return Ok{};
}

// One contract for the asset (issue 20): what the validator accepts plays
// to finite motion and writes a BVH our reader reads. Lengths (root
// positions and heights, offsets, parameter planes) are at most 1e6 m, so
// that a character's sums of them stay far inside a float and the written
// BVH's numbers inside the reader's 1e9; headings at most 1e6 rad (their
// cos/sin stay meaningful). Joint names obey the BVH reader: 1 to 256
// bytes, no control characters (a newline would end the name), no leading
// or trailing blank (the reader trims them). End sites: at most kMaxJoints.
constexpr float kMaxAssetLength = 1e6f;
constexpr float kMaxAssetHeading = 1e6f;
constexpr std::size_t kMaxJointName = 256;

bool bounded(float v, float limit) { return std::isfinite(v) && std::fabs(v) <= limit; }
bool bounded(Vec3 v, float limit) {
  return bounded(v.x, limit) && bounded(v.y, limit) && bounded(v.z, limit);
}

std::string bvh_name_problem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxJointName) return "is longer than 256 bytes";
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7F) return "holds a control character (a BVH file could not hold it)";
  }
  if (name.front() == ' ' || name.back() == ' ')
    return "begins or ends with a space (a BVH reader trims it)";
  return {};
}

Status validate_bounds(const AssetData& a, const std::string& file) {
  auto fail = [&](std::string message) -> Status { return Error{file, 0, std::move(message)}; };
  const Skeleton& s = a.skeleton;
  for (std::size_t j = 0; j < s.names.size(); ++j)
    if (const std::string p = bvh_name_problem(s.names[j]); !p.empty())
      return fail("the name of joint " + std::to_string(j) + " " + p);
  for (std::size_t j = 0; j < s.offsets.size(); ++j)
    if (!bounded(s.offsets[j], kMaxAssetLength))
      return fail("joint " + std::to_string(j) + "'s offset is not finite or above 1e6 m");
  if (s.end_sites.size() > static_cast<std::size_t>(kMaxJoints))
    return fail("more than " + std::to_string(kMaxJoints) + " end sites");
  for (const EndSite& e : s.end_sites)
    if (!bounded(e.offset, kMaxAssetLength))
      return fail("an end site's offset is not finite or above 1e6 m");
  for (std::size_t f = 0; f < a.roots.size(); ++f) {
    const RootSample& r = a.roots[f];
    if (!bounded(r.x, kMaxAssetLength) || !bounded(r.z, kMaxAssetLength) ||
        !bounded(r.height, kMaxAssetLength) || !bounded(r.heading, kMaxAssetHeading))
      return fail("root sample " + std::to_string(f) +
                  " is not finite or out of range (positions and height at most 1e6 m, "
                  "heading at most 1e6 rad)");
  }
  for (std::size_t p = 0; p < a.parameter_spaces.size(); ++p) {
    const ParameterSpace& sp = a.parameter_spaces[p];
    if (!bounded(sp.origin, kMaxAssetLength) || !bounded(sp.u_min, kMaxAssetLength) ||
        !bounded(sp.u_max, kMaxAssetLength) || !bounded(sp.v_min, kMaxAssetLength) ||
        !bounded(sp.v_max, kMaxAssetLength) || !bounded(sp.residual, kMaxAssetLength))
      return fail("parameter space " + std::to_string(p) + "'s plane lies beyond 1e6 m");
  }
  for (const PlanePoint& q : a.hull)
    if (!bounded(q.a, kMaxAssetLength) || !bounded(q.b, kMaxAssetLength))
      return fail("a hull point lies beyond 1e6 m");
  for (std::size_t g = 0; g < a.grid_points.size(); ++g)
    if (!bounded(a.grid_points[g].reached.a, kMaxAssetLength) ||
        !bounded(a.grid_points[g].reached.b, kMaxAssetLength))
      return fail("grid point " + std::to_string(g) + "'s reached point lies beyond 1e6 m");
  return Ok{};
}

}  // namespace

Status validate_asset(const AssetData& a, const std::string& file) {
  auto fail = [&](std::string message) -> Status { return Error{file, 0, std::move(message)}; };
  if (Status s = validate_skeleton(a.skeleton); !s) return fail(s.error().message);
  if (Status s = validate_bounds(a, file); !s) return s;
  const int joints = a.joint_count();
  if (joints < 1 || joints > kMaxJoints)
    return fail("the skeleton has " + std::to_string(joints) + " joints (expected 1 to " +
                std::to_string(kMaxJoints) + ")");
  if (!(std::isfinite(a.fps) && a.fps >= 1.0 && a.fps <= 1000.0))
    return fail("the working rate is not between 1 and 1000 fps");
  const std::int64_t frames = static_cast<std::int64_t>(a.roots.size());
  if (frames > kMaxFrames) return fail("more than " + std::to_string(kMaxFrames) + " frames");
  const std::int64_t per_frame = 4 * static_cast<std::int64_t>(a.joint_stride());
  if (static_cast<std::int64_t>(a.rotations.size()) != frames * per_frame)
    return fail("rotations hold " + std::to_string(a.rotations.size()) + " values, expected " +
                std::to_string(frames * per_frame) + " (frames times 4 times the joint stride)");
  for (std::int64_t f = 0; f < frames; ++f)
    for (int j = 0; j < a.joint_stride(); ++j)
      if (!unit(a.rotation(static_cast<int>(f), j)))
        return fail("a joint rotation is not a unit quaternion");
  for (const RootSample& r : a.roots)
    if (!finite(r.x) || !finite(r.z) || !finite(r.heading) || !finite(r.height) ||
        !(std::fabs(r.cos_heading - std::cos(r.heading)) < 1e-4f) ||
        !(std::fabs(r.sin_heading - std::sin(r.heading)) < 1e-4f))
      return fail("a root sample is not finite or its heading's cos/sin do not match it");

  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    const Segment& seg = a.segments[s];
    if (seg.frame_count < 2 || seg.first_frame < 0 ||
        static_cast<std::int64_t>(seg.first_frame) + seg.frame_count > frames)
      return fail("segment " + std::to_string(s) +
                  " lies outside the frame arrays or has fewer "
                  "than 2 frames");
    if (seg.clip < 0 || seg.clip >= static_cast<int>(a.clip_names.size()) || seg.source_first < 0)
      return fail("segment " + std::to_string(s) + " names no clip");
  }
  if (a.fat_edges.empty()) return fail("the graph has no fat edge");
  if (a.hubs.empty()) return fail("the graph has no hub");
  const int hubs = static_cast<int>(a.hubs.size());
  const int segments = static_cast<int>(a.segments.size());
  std::int64_t next_member = 0;
  for (std::size_t k = 0; k < a.fat_edges.size(); ++k) {
    const FatEdge& e = a.fat_edges[k];
    const std::string which = "fat edge " + std::to_string(k);
    if (e.from_hub < 0 || e.from_hub >= hubs || e.to_hub < 0 || e.to_hub >= hubs)
      return fail(which + " joins hubs that do not exist");
    if (e.member_count < 1 || e.member_count > kMaxMembersPerFatEdge ||
        e.first_member != next_member ||
        static_cast<std::int64_t>(e.first_member) + e.member_count >
            static_cast<std::int64_t>(a.members.size()))
      return fail(which + " has a member range outside the member table");
    next_member += e.member_count;
    if (e.reference < 0 || e.reference >= e.member_count)
      return fail(which + " has no valid reference member");
    const Member& ref = a.members[static_cast<std::size_t>(e.first_member + e.reference)];
    if (ref.segment < 0 || ref.segment >= segments)
      return fail(which + "'s reference names no segment");
    const int ref_frames = a.segments[static_cast<std::size_t>(ref.segment)].frame_count;
    for (int i = 0; i < e.member_count; ++i) {
      const Member& m = a.members[static_cast<std::size_t>(e.first_member + i)];
      if (m.segment < 0 || m.segment >= segments)
        return fail(which + " has a member that names no segment");
      if (m.time_map_first < 0 || static_cast<std::int64_t>(m.time_map_first) + ref_frames >
                                      static_cast<std::int64_t>(a.time_maps.size()))
        return fail(which + " has a time map outside the time-map table");
      const float last =
          static_cast<float>(a.segments[static_cast<std::size_t>(m.segment)].frame_count - 1);
      const float* map = a.time_maps.data() + m.time_map_first;
      if (map[0] != 0.0f || std::fabs(map[ref_frames - 1] - last) > 1e-3f)
        return fail(which + ": a time map does not run from the member's first to its last frame");
      for (int r = 1; r < ref_frames; ++r)
        if (!(map[r] > map[r - 1]) || !finite(map[r]))
          return fail(which + ": a time map is not strictly increasing");
    }
  }
  if (next_member != static_cast<std::int64_t>(a.members.size()))
    return fail("the member table holds members of no fat edge");
  for (std::size_t h = 0; h < a.hubs.size(); ++h) {
    if (a.hubs[h].out_edges.empty())
      return fail("hub " + std::to_string(h) + " has no fat edge leaving it");
    for (std::int32_t e : a.hubs[h].out_edges)
      if (e < 0 || e >= static_cast<int>(a.fat_edges.size()) ||
          a.fat_edges[static_cast<std::size_t>(e)].from_hub != static_cast<int>(h))
        return fail("hub " + std::to_string(h) + " lists a fat edge that does not leave it");
  }
  if (!(std::isfinite(a.height) && a.height > 0.0f && a.height < 100.0f))
    return fail("the character's height is not between 0 and 100 m");
  if (Status s = validate_legs(a, file); !s) return s;
  return validate_parameter_spaces(a, file);
}

namespace {

// The members' angular acceleration p99 (rad/s²) and largest rotation step
// (rad per frame): see Asset.
struct MemberMotion {
  float acceleration_p99 = 0.0f, step_max = 0.0f;
};
MemberMotion member_motion(const AssetData& d) {
  MemberMotion r;
  const double fps = d.fps;
  const int joints = d.joint_count();
  std::vector<float> largest;
  for (const Segment& s : d.segments) {
    for (int f = s.first_frame; f + 1 < s.first_frame + s.frame_count; ++f)
      for (int j = 0; j < joints; ++j)
        r.step_max = std::max(r.step_max, angle_between(d.rotation(f, j), d.rotation(f + 1, j)));
    for (int f = s.first_frame + 1; f + 1 < s.first_frame + s.frame_count; ++f) {
      float most = 0.0f;
      for (int j = 0; j < joints; ++j) {
        const Quat a = d.rotation(f - 1, j), b = d.rotation(f, j), c = d.rotation(f + 1, j);
        const Vec3 turn = rotation_vector(c * conjugate(b)) - rotation_vector(b * conjugate(a));
        most = std::max(most, length(turn));
      }
      largest.push_back(static_cast<float>(most * fps * fps));
    }
  }
  if (largest.empty()) return r;
  const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(largest.size() - 1));
  std::nth_element(largest.begin(), largest.begin() + k, largest.end());
  r.acceleration_p99 = largest[static_cast<std::size_t>(k)];
  return r;
}

}  // namespace

Result<Asset> Asset::build(AssetData data, const std::string& file) {
  if (Status s = validate_asset(data, file); !s) return s.error();
  Asset asset;
  asset.data_ = std::move(data);
  asset.checked_ = true;
  const MemberMotion motion = member_motion(asset.data_);
  asset.angular_acceleration_p99_ = motion.acceleration_p99;
  asset.rotation_step_max_ = motion.step_max;
  return asset;
}

AssetData Asset::release() && {
  checked_ = false;
  angular_acceleration_p99_ = rotation_step_max_ = 0.0f;
  AssetData out = std::move(data_);
  data_ = AssetData{};
  return out;
}

}  // namespace fg::rt
