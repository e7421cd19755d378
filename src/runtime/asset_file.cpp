#include "fatgraph/runtime/asset_file.h"

#include <sys/stat.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fatgraph/core/atomic_file.h"

namespace fg::rt {

static_assert(std::endian::native == std::endian::little,
              "the asset format is little-endian; a big-endian port must swap bytes here");

namespace {

constexpr char kMagic[8] = {'F', 'A', 'T', 'G', 'R', 'A', 'P', 'H'};
constexpr std::size_t kHeaderBytes = 32;
// Strings in the file (names) are short; longer ones mean corruption.
constexpr std::uint32_t kMaxStringBytes = 4096;

std::uint64_t fnv1a(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void pod(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void array(std::span<const T> values) {
    pod(static_cast<std::uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), p, p + values.size_bytes());
  }
  void string(const std::string& s) {
    pod(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads the payload; every read checks the bytes left first, so a count
// read from a corrupt file can never make it allocate or read past the end.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool failed() const { return failed_; }
  bool at_end() const { return pos_ == bytes_.size(); }

  template <typename T>
  T pod() {
    T v{};
    if (failed_ || bytes_.size() - pos_ < sizeof(T)) {
      failed_ = true;
      return v;
    }
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> array() {
    const auto n = pod<std::uint64_t>();
    if (failed_ || n > (bytes_.size() - pos_) / sizeof(T)) {
      failed_ = true;
      return {};
    }
    std::vector<T> v(static_cast<std::size_t>(n));
    // An empty vector's data() may be null, which memcpy must never get.
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, static_cast<std::size_t>(n) * sizeof(T));
    pos_ += static_cast<std::size_t>(n) * sizeof(T);
    return v;
  }
  std::string string() {
    const auto n = pod<std::uint32_t>();
    if (failed_ || n > kMaxStringBytes || n > bytes_.size() - pos_) {
      failed_ = true;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  // A count of items each taking at least `min_bytes` in the rest of the file.
  std::uint32_t count(std::size_t min_bytes) {
    const auto n = pod<std::uint32_t>();
    if (failed_ || n > (bytes_.size() - pos_) / min_bytes) {
      failed_ = true;
      return 0;
    }
    return n;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool failed_ = false;
};

// Plain records as they are stored (no padding: each is 4-byte fields).
struct SkeletonJointRecord {
  std::int32_t parent;
  Vec3 offset;
  std::int32_t rotation_order;
  std::int32_t has_position_channels;
};
struct EndSiteRecord {
  std::int32_t joint;
  Vec3 offset;
};
struct FatEdgeRecord {
  std::int32_t from_hub, to_hub, first_member, member_count, reference;
};
static_assert(sizeof(SkeletonJointRecord) == 24 && sizeof(EndSiteRecord) == 16 &&
              sizeof(FatEdgeRecord) == 20 && sizeof(Segment) == 16 && sizeof(Member) == 8 &&
              sizeof(RootSample) == 24 && sizeof(Quat) == 16 && sizeof(ParameterSpace) == 96 &&
              sizeof(GridPoint) == 16 && sizeof(GridEntry) == 8 && sizeof(PlanePoint) == 8 &&
              sizeof(Leg) == 28);

void write_payload(Writer& w, const AssetData& a) {
  const Skeleton& s = a.skeleton;
  w.pod(static_cast<std::uint32_t>(s.joint_count()));
  for (int j = 0; j < s.joint_count(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    w.string(s.names[u]);
    w.pod(SkeletonJointRecord{s.parents[u], s.offsets[u],
                              static_cast<std::int32_t>(s.rotation_orders[u]),
                              s.has_position_channels[u] ? 1 : 0});
  }
  std::vector<EndSiteRecord> ends;
  for (const EndSite& e : s.end_sites) ends.push_back({e.joint, e.offset});
  w.array(std::span<const EndSiteRecord>(ends));
  w.pod(a.fps);
  w.array(std::span<const float>(a.rotations));
  w.array(std::span<const RootSample>(a.roots));
  w.array(std::span<const Segment>(a.segments));
  w.array(std::span<const Member>(a.members));
  w.array(std::span<const float>(a.time_maps));
  w.pod(static_cast<std::uint32_t>(a.fat_edges.size()));
  for (const FatEdge& e : a.fat_edges) {
    w.pod(FatEdgeRecord{e.from_hub, e.to_hub, e.first_member, e.member_count, e.reference});
    w.string(e.name);
  }
  w.pod(static_cast<std::uint32_t>(a.hubs.size()));
  for (const Hub& h : a.hubs) {
    w.string(h.name);
    w.array(std::span<const std::int32_t>(h.out_edges));
  }
  w.pod(static_cast<std::uint32_t>(a.clip_names.size()));
  for (const std::string& c : a.clip_names) w.string(c);
  w.pod(a.height);
  w.array(std::span<const ParameterSpace>(a.parameter_spaces));
  w.array(std::span<const GridPoint>(a.grid_points));
  w.array(std::span<const GridEntry>(a.grid_entries));
  w.array(std::span<const PlanePoint>(a.hull));
  w.array(std::span<const Leg>(a.legs));
  w.array(std::span<const std::uint8_t>(a.contacts));
}

bool read_payload(Reader& r, AssetData& a) {
  Skeleton& s = a.skeleton;
  const std::uint32_t joints = r.count(4 + sizeof(SkeletonJointRecord));
  if (joints > static_cast<std::uint32_t>(kMaxJoints)) return false;
  for (std::uint32_t j = 0; j < joints && !r.failed(); ++j) {
    std::string name = r.string();
    const auto rec = r.pod<SkeletonJointRecord>();
    if (rec.rotation_order < 0 || rec.rotation_order > 5) return false;
    s.names.push_back(std::move(name));
    s.parents.push_back(rec.parent);
    s.offsets.push_back(rec.offset);
    s.rotation_orders.push_back(static_cast<RotationOrder>(rec.rotation_order));
    s.has_position_channels.push_back(rec.has_position_channels != 0);
  }
  for (const EndSiteRecord& e : r.array<EndSiteRecord>())
    s.end_sites.push_back({e.joint, e.offset});
  a.fps = r.pod<double>();
  a.rotations = r.array<float>();
  a.roots = r.array<RootSample>();
  a.segments = r.array<Segment>();
  a.members = r.array<Member>();
  a.time_maps = r.array<float>();
  const std::uint32_t edges = r.count(sizeof(FatEdgeRecord) + 4);
  for (std::uint32_t k = 0; k < edges && !r.failed(); ++k) {
    const auto rec = r.pod<FatEdgeRecord>();
    FatEdge e{rec.from_hub,     rec.to_hub,    rec.first_member,
              rec.member_count, rec.reference, r.string()};
    a.fat_edges.push_back(std::move(e));
  }
  const std::uint32_t hubs = r.count(4 + 8);
  for (std::uint32_t h = 0; h < hubs && !r.failed(); ++h) {
    Hub hub;
    hub.name = r.string();
    hub.out_edges = r.array<std::int32_t>();
    a.hubs.push_back(std::move(hub));
  }
  const std::uint32_t clips = r.count(4);
  for (std::uint32_t c = 0; c < clips && !r.failed(); ++c) a.clip_names.push_back(r.string());
  a.height = r.pod<float>();
  a.parameter_spaces = r.array<ParameterSpace>();
  a.grid_points = r.array<GridPoint>();
  a.grid_entries = r.array<GridEntry>();
  a.hull = r.array<PlanePoint>();
  a.legs = r.array<Leg>();
  a.contacts = r.array<std::uint8_t>();
  return !r.failed() && r.at_end();
}

}  // namespace

std::vector<std::uint8_t> serialize_asset(const AssetData& asset) {
  Writer payload;
  write_payload(payload, asset);
  Writer file;
  for (char c : kMagic) file.pod(c);
  file.pod(kAssetVersion);
  file.pod(std::uint32_t{0});
  file.pod(static_cast<std::uint64_t>(payload.bytes().size()));
  file.pod(fnv1a(payload.bytes()));
  auto& out = file.bytes();
  out.insert(out.end(), payload.bytes().begin(), payload.bytes().end());
  return std::move(out);
}

Result<Asset> deserialize_asset(std::span<const std::uint8_t> bytes, const std::string& file) {
  auto fail = [&](std::string message) -> Result<Asset> {
    return Error{file, 0, std::move(message)};
  };
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return fail(
        "not a fatgraph asset (expected the tag FATGRAPH at the start; compile one with "
        "'fatgraph compile')");
  Reader header(bytes.subspan(8, kHeaderBytes - 8));
  const auto version = header.pod<std::uint32_t>();
  const auto reserved = header.pod<std::uint32_t>();
  const auto length = header.pod<std::uint64_t>();
  const auto hash = header.pod<std::uint64_t>();
  if (version != kAssetVersion)
    return fail("asset format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kAssetVersion) + " (compile the project again)");
  if (reserved != 0) return fail("corrupt header (reserved field is not 0)");
  if (length != bytes.size() - kHeaderBytes)
    return fail("the header says " + std::to_string(length) + " payload bytes, the file has " +
                std::to_string(bytes.size() - kHeaderBytes) + " (truncated or corrupt)");
  const auto payload = bytes.subspan(kHeaderBytes);
  if (fnv1a(payload) != hash) return fail("checksum mismatch (the file is corrupt)");
  AssetData data;
  Reader r(payload);
  if (!read_payload(r, data)) return fail("corrupt payload (a count or string runs past its data)");
  return Asset::build(std::move(data), file);
}

Status save_asset(const std::string& path, const Asset& asset) {
  if (!asset.checked())
    return Error{path, 0, "the asset is empty (not made by Asset::build); nothing to save",
                 ErrorCode::kInvalidArgument, "asset"};
  const std::vector<std::uint8_t> bytes = serialize_asset(asset.data());
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) return Error{path, 0, "cannot write", ErrorCode::kIo};
    return Ok{};
  });
}

Result<Asset> load_asset(const std::string& path) {
  struct stat st {};
  // errno tells a missing file from a symlink loop or a folder without access.
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    return Error{path, 0, std::string("cannot open the file: ") + std::strerror(e),
                 e == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo};
  }
  if (!S_ISREG(st.st_mode)) return Error{path, 0, "not a regular file"};
  if (static_cast<std::uint64_t>(st.st_size) > kMaxAssetBytes)
    return Error{
        path, 0,
        "larger than the " + std::to_string(kMaxAssetBytes >> 30) + " GiB an asset may have"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, 0, std::string("cannot open the file: ") + std::strerror(errno)};
  // The tag first: a large file that is no asset (zeros, a video) is named
  // so without being read whole (it would say "out of memory" instead).
  std::array<std::uint8_t, kHeaderBytes> head{};
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  if (in.gcount() < static_cast<std::streamsize>(sizeof kMagic) ||
      std::memcmp(head.data(), kMagic, sizeof kMagic) != 0)
    return deserialize_asset({head.data(), static_cast<std::size_t>(in.gcount())}, path);
  in.clear();
  in.seekg(0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(st.st_size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (in.gcount() != static_cast<std::streamsize>(bytes.size()))
    return Error{path, 0, "the file changed size while it was read"};
  return deserialize_asset(bytes, path);
}

}  // namespace fg::rt
