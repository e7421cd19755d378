// The compiled fat graph: everything a character needs to play, in flat
// arrays indexed by integers, immutable once built and shared by every
// character (ozz-animation's runtime-data idea; DESIGN.md step 8).
//
// Units and frames. Lengths are metres, angles radians, Y is up. Every
// segment is stored at the asset's working rate `fps`; frame k of a segment
// is at k / fps seconds after its start. A segment's first and last frames
// are hub frames (the poses where fat edges meet).
//
// Root motion (Shin & Oh section 5.1). The root's horizontal position and
// its heading (rotation about Y) are not stored as absolute values but
// relative to the segment's own start: origin at the start root on the
// floor, +Z the start heading. `root_path` holds, per frame, the root's
// floor position (x, z) and unwrapped heading change in that frame; the
// per-frame deltas of the paper are differences of consecutive entries
// rotated into the earlier frame's heading, which keeps deltas between
// fractional frames (time warping) exact. The rest of the root's pose
// (height above the floor and tilt, the root rotation with its heading
// removed) is stored per frame like a joint.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/core/skeleton.h"
#include "fatgraph/runtime/parameter_space.h"

namespace fg::rt {

// Limits every asset obeys (checked on load), so that characters can size
// their buffers once and indices fit in 32 bits.
inline constexpr int kMaxJoints = 1024;
inline constexpr int kMaxMembersPerFatEdge = 4096;
inline constexpr std::int64_t kMaxFrames = 50'000'000;
inline constexpr int kMaxLegs = 8;

// Root of one frame in its segment's start frame (see the top of the file).
// The start frame's axes: +Z the start heading, +X = +Y x +Z (to the
// character's left when +Z is where it faces), +Y up.
struct RootSample {
  float x = 0.0f;        // metres, along the start frame's X axis
  float z = 0.0f;        // metres, along the start heading
  float heading = 0.0f;  // radians about +Y since the segment's start (unwrapped)
  float height = 0.0f;   // metres above the floor
  // cos and sin of `heading`, so that a character turns deltas into its own
  // frame without trigonometry per member and frame.
  float cos_heading = 1.0f;
  float sin_heading = 0.0f;
};

// A motion segment: `frame_count` consecutive frames of one source clip,
// stored from `first_frame` in the frame arrays.
struct Segment {
  std::int32_t first_frame = 0;   // into the asset's rotations (times joints) and roots
  std::int32_t frame_count = 0;   // >= 2
  std::int32_t clip = 0;          // source clip index (into the asset's clip_names)
  std::int32_t source_first = 0;  // the segment's first frame in that clip
};

// One segment of a fat edge with the time correspondence from the fat
// edge's reference member to it: `time_map[r]` is the member's (fractional)
// frame that matches the reference's frame r, strictly increasing, from 0 to
// the member's last frame. Between reference frames the map is linear.
struct Member {
  std::int32_t segment = 0;
  std::int32_t time_map_first = 0;  // into the asset's time_maps; reference frame_count entries
};

struct FatEdge {
  std::int32_t from_hub = 0;
  std::int32_t to_hub = 0;
  std::int32_t first_member = 0;  // into the asset's members
  std::int32_t member_count = 0;  // >= 1
  std::int32_t reference = 0;     // index among this edge's members
  std::string name;               // may be empty
};

// A leg the run time may plant (foot locking, Character): the joints the
// two-bone IK turns (hip, knee) and the one it places (ankle), each an
// ancestor of the next, and `contact`, the joint that touches the floor
// (the ankle itself, or a toe below it). The compiler finds them from the
// data (offline/foot_contacts.h: the lowest joint of each branch, and above
// it the first two long bones), and the knee's hinge: the unit axis, in the
// knee's own frame, about which the takes bend it (the IK bends a straight
// leg about it, so it never folds backwards).
struct Leg {
  std::int32_t hip = 0;
  std::int32_t knee = 0;
  std::int32_t ankle = 0;
  std::int32_t contact = 0;
  Vec3 hinge{1.0f, 0.0f, 0.0f};
};

struct Hub {
  std::string name;
  // Fat edges that leave this hub, largest first; the first is the default
  // continuation when the caller queues nothing.
  std::vector<std::int32_t> out_edges;
};

// The asset's contents as plain data, for the code that makes an asset:
// the compiler, the loader, tools that derive one asset from another, and
// tests. Anything may be written here; only Asset::build() turns it into an
// Asset, and only after validate_asset() accepted it.
struct AssetData {
  Skeleton skeleton;  // the character; joint 0 is the root that moves
  double fps = 30.0;  // working rate of every segment
  // Joint rotations, frame-major, each frame a structure of arrays: the w
  // components of joints 0..joint_stride()-1, then the x, y and z ones
  // (joints past joint_count() are identity padding), so the blend runs
  // over joints in SIMD lanes. Joint 0 is the root's tilt (heading removed).
  std::vector<float> rotations;   // frames * 4 * joint_stride()
  std::vector<RootSample> roots;  // frames
  std::vector<Segment> segments;
  std::vector<Member> members;
  std::vector<float> time_maps;
  std::vector<FatEdge> fat_edges;
  std::vector<Hub> hubs;
  std::vector<std::string> clip_names;
  // The character's standing height (metres, measured on clip 0 as import
  // does); errors and distances are reported as fractions of it.
  float height = 1.7f;
  // 2D parameter spaces (parameter_space.h), at most one per fat edge, with
  // their grids and hulls.
  std::vector<ParameterSpace> parameter_spaces;
  std::vector<GridPoint> grid_points;
  std::vector<GridEntry> grid_entries;
  std::vector<PlanePoint> hull;
  // Foot contacts (may be empty: no locking). `contacts` holds, per frame,
  // one byte per leg: 1 when that leg's contact joint is planted in the
  // source take (labelled offline: near its floor and slow), else 0.
  std::vector<Leg> legs;
  std::vector<std::uint8_t> contacts;  // frames * legs.size()

  int joint_count() const { return skeleton.joint_count(); }
  int frame_count() const { return static_cast<int>(roots.size()); }
  int max_members() const;

  std::span<const Member> edge_members(int fat_edge) const {
    const FatEdge& e = fat_edges[static_cast<std::size_t>(fat_edge)];
    return {members.data() + e.first_member, static_cast<std::size_t>(e.member_count)};
  }
  const Segment& reference_segment(int fat_edge) const {
    const FatEdge& e = fat_edges[static_cast<std::size_t>(fat_edge)];
    return segments[static_cast<std::size_t>(
        members[static_cast<std::size_t>(e.first_member + e.reference)].segment)];
  }
  // joint_count() rounded up to a multiple of 8 (one AVX register of floats).
  int joint_stride() const { return (joint_count() + 7) / 8 * 8; }
  const float* frame_rotations(int frame) const {
    return rotations.data() +
           static_cast<std::size_t>(frame) * 4 * static_cast<std::size_t>(joint_stride());
  }
  Quat rotation(int frame, int joint) const {
    const float* f = frame_rotations(frame);
    const auto s = static_cast<std::size_t>(joint_stride());
    const auto j = static_cast<std::size_t>(joint);
    return {f[j], f[s + j], f[2 * s + j], f[3 * s + j]};
  }
  // Fat edge by name, or by index written in decimal; -1 when none.
  int find_fat_edge(std::string_view name_or_index) const;
};

// The compiled fat graph as characters play it: immutable and checked.
// An Asset comes only from Asset::build() (which the compiler and
// load_asset()/deserialize_asset() call), so every Asset a character sees
// was accepted by validate_asset(); nothing can change it afterwards, since
// its data are reachable only through the const views below. A
// default-constructed Asset is empty and unchecked, and Character::create
// refuses it. Copying is allowed (it copies the tables); characters keep a
// pointer, so an asset must outlive the characters that play it.
class Asset {
 public:
  Asset() = default;

  // Validates `data` (validate_asset(), errors named after `file`) and makes
  // the checked asset from it. O(size of the data).
  [[nodiscard]] static Result<Asset> build(AssetData data, const std::string& file);

  // Whether this asset came from build(); false only for a default one.
  bool checked() const { return checked_; }
  // Everything, read-only: what a tool copies to derive another asset.
  const AssetData& data() const { return data_; }
  // Gives the data back (for a tool deriving another asset without a copy);
  // the asset is left empty and unchecked.
  AssetData release() &&;

  // The tables of AssetData, read-only (see there for what each holds).
  const Skeleton& skeleton() const { return data_.skeleton; }
  double fps() const { return data_.fps; }
  float height() const { return data_.height; }
  std::span<const float> rotations() const { return data_.rotations; }
  std::span<const RootSample> roots() const { return data_.roots; }
  std::span<const Segment> segments() const { return data_.segments; }
  std::span<const Member> members() const { return data_.members; }
  std::span<const float> time_maps() const { return data_.time_maps; }
  std::span<const FatEdge> fat_edges() const { return data_.fat_edges; }
  std::span<const Hub> hubs() const { return data_.hubs; }
  std::span<const std::string> clip_names() const { return data_.clip_names; }
  std::span<const ParameterSpace> parameter_spaces() const { return data_.parameter_spaces; }
  std::span<const GridPoint> grid_points() const { return data_.grid_points; }
  std::span<const GridEntry> grid_entries() const { return data_.grid_entries; }
  std::span<const PlanePoint> hull() const { return data_.hull; }
  std::span<const Leg> legs() const { return data_.legs; }
  std::span<const std::uint8_t> contacts() const { return data_.contacts; }
  // How hard the members' joints accelerate: per inner frame of every
  // segment the largest joint's angular acceleration (second differences of
  // rotation vectors at fps), its 99th percentile. Derived by build(); the
  // scale CharacterOptions::inertialization_acceleration is counted in.
  // [Units] rad/s².
  float angular_acceleration_p99() const { return angular_acceleration_p99_; }
  // The largest turn of any joint between two frames of a segment (the
  // root's in the heading frame). Derived by build(): what
  // CharacterOptions::offset_steps_within_members keeps hub offsets within.
  // [Units] radians per frame at fps().
  float rotation_step_max() const { return rotation_step_max_; }

  int joint_count() const { return data_.joint_count(); }
  int frame_count() const { return data_.frame_count(); }
  int max_members() const { return data_.max_members(); }
  std::span<const Member> edge_members(int fat_edge) const { return data_.edge_members(fat_edge); }
  const Segment& reference_segment(int fat_edge) const { return data_.reference_segment(fat_edge); }
  int joint_stride() const { return data_.joint_stride(); }
  const float* frame_rotations(int frame) const { return data_.frame_rotations(frame); }
  Quat rotation(int frame, int joint) const { return data_.rotation(frame, joint); }
  int find_fat_edge(std::string_view name_or_index) const {
    return data_.find_fat_edge(name_or_index);
  }

 private:
  AssetData data_;
  bool checked_ = false;
  float angular_acceleration_p99_ = 0.0f;
  float rotation_step_max_ = 0.0f;
};

// Every invariant above: sizes agree, counts within the limits, indices in
// range, segments inside the frame arrays and at least 2 frames, time maps
// strictly increasing from 0 to the member's last frame, every hub's
// out_edges leaving it, every value finite, every quaternion unit within
// 1e-3, each root sample's cos/sin matching its heading within 1e-4, a
// positive height, and every parameter space sound (one per fat edge at
// most, its joint and time inside the edge, orthonormal axes, a box of
// finite extent, grid and hull ranges inside their tables, every grid
// point's entries naming members of its edge, non-zero, in [-2, 3]
// (negative ones from extrapolation) and summing to 1 within 1e-3, its
// landing point finite), and at most kMaxLegs legs whose hip, knee, ankle
// and contact joints exist and descend from each other in that order
// (ankle == contact allowed) and whose hinge is a unit vector, with one contact byte (0 or 1) per
// leg and frame. `file` names the errors. Asset::build() runs it, so characters can rely on it.
[[nodiscard]] Status validate_asset(const AssetData& asset, const std::string& file);

}  // namespace fg::rt
