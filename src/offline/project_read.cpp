// Reading a project file (load_project): strict JSON, then every field with
// its type and range, then the in-memory checks. Each step returns the first
// error it finds; messages name the field ("edges[3].from: ...").
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/offline/project.h"
#include "parameter_settings_json.h"
#include "project_internal.h"
#include "strict_json.h"
#include "utf8_text.h"

namespace fg {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// What a project file may be: its size, and how deep its JSON nests.
constexpr std::uint64_t kMaxProjectBytes = 256ull << 20;
constexpr int kMaxJsonDepth = 64;

Status read_int(const json& v, const std::string& where, int& out) {
  if (!v.is_number_integer()) {
    if (v.is_number()) return invalid(where + ": expected an integer, got " + v.dump());
    return invalid(where + ": expected an integer, got " + v.type_name());
  }
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      return invalid(where + ": " + v.dump() + " is too large");
    out = static_cast<int>(v.get<std::uint64_t>());
    return Ok{};
  }
  const auto x = v.get<std::int64_t>();
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    return invalid(where + ": " + v.dump() + " is out of range");
  out = static_cast<int>(x);
  return Ok{};
}

Status read_double(const json& v, const std::string& where, double& out) {
  // JSON has no NaN or infinity; a NaN written by some other tool shows up
  // as null, an overflowing literal as infinity.
  if (!v.is_number()) return invalid(where + ": expected a number, got " + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) return invalid(where + ": expected a finite number");
  out = x;
  return Ok{};
}

// A JSON object with a fixed set of keys: unknown keys are refused (they are
// usually typos of a real one), missing required keys named. The readers
// fill `out` only on success.
class ObjectReader {
 public:
  static Result<ObjectReader> open(const json& j, std::string where,
                                   std::initializer_list<const char*> keys) {
    if (!j.is_object())
      return invalid((where.empty() ? std::string("the file") : where) +
                     ": expected an object, got " + j.type_name());
    for (const auto& item : j.items()) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; }) !=
          keys.end())
        continue;
      std::string known;
      for (const char* k : keys) known += std::string(known.empty() ? "" : ", ") + k;
      return invalid(join_path(where, item.key()) + ": unknown key (expected one of: " + known +
                     ")");
    }
    return ObjectReader(j, std::move(where));
  }

  std::string path(const char* key) const { return join_path(where_, key); }
  bool has(const char* key) const { return j_->contains(key); }

  Result<const json*> at(const char* key) const {
    const auto it = j_->find(key);
    if (it == j_->end()) return invalid(path(key) + ": missing");
    return &*it;
  }

  Result<const json*> array(const char* key) const {
    auto v = at(key);
    if (v && !(*v)->is_array())
      return invalid(path(key) + ": expected an array, got " + (*v)->type_name());
    return v;
  }

  Status string(const char* key, std::string& out) const {
    auto v = at(key);
    if (!v) return v.error();
    if (!(*v)->is_string())
      return invalid(path(key) + ": expected a string, got " + (*v)->type_name());
    out = (*v)->get<std::string>();
    return Ok{};
  }

  // A key that may be left out; `out` keeps its value then.
  Status boolean(const char* key, bool& out) const {
    if (!has(key)) return Ok{};
    const json& v = **at(key);
    if (!v.is_boolean())
      return invalid(path(key) + ": expected true or false, got " + v.type_name());
    out = v.get<bool>();
    return Ok{};
  }

  Status integer(const char* key, int& out) const {
    auto v = at(key);
    if (!v) return v.error();
    return read_int(**v, path(key), out);
  }

  Status number(const char* key, double& out) const {
    auto v = at(key);
    if (!v) return v.error();
    return read_double(**v, path(key), out);
  }

  // A number that may be left out (nullopt then).
  Status optional_number(const char* key, std::optional<double>& out) const {
    if (!has(key)) return Ok{};
    double x = 0.0;
    if (Status s = number(key, x); !s) return s;
    out = x;
    return Ok{};
  }

 private:
  ObjectReader(const json& j, std::string where) : j_(&j), where_(std::move(where)) {}

  const json* j_;
  std::string where_;
};

class ProjectReader {
 public:
  explicit ProjectReader(fs::path folder) : folder_(std::move(folder)) {}

  Result<Project> read(const json& root) {
    auto r = ObjectReader::open(root, "",
                                {"format", "version", "character", "clips", "metric", "build",
                                 "hubs", "edges", "fat_edges", "assignments", "parameterization"});
    if (!r) return r.error();
    if (Status s = read_format(*r); !s) return s.error();
    Project p;
    if (Status s = read_clips(*r, p); !s) return s.error();
    fr_.first = clip_first_frames(p);
    if (r->has("character"))
      if (Status s = read_character(**r->at("character"), p); !s) return s.error();
    if (Status s = read_settings(*r, p); !s) return s.error();
    if (Status s = read_hubs(*r, p); !s) return s.error();
    if (Status s = read_edges(*r, p); !s) return s.error();
    if (Status s = read_fat_edges(*r, p); !s) return s.error();
    if (r->has("assignments"))
      if (Status s = read_assignments(*r, p); !s) return s.error();
    if (r->has("parameterization"))
      parameterization_ = read_parameterization(**r->at("parameterization"), p);
    p.graph.pose_threshold = p.pose_threshold;
    p.graph.edge_threshold = p.edge_threshold;
    return p;
  }

  // What reading "parameterization" found: its error is reported where
  // validate_project checks the settings (check_project), not before the
  // checks that come first there.
  const Status& parameterization() const { return parameterization_; }

 private:
  static Status read_parameterization(const json& j, Project& p) {
    if (!j.is_object())
      return invalid(std::string("parameterization: expected an object, got ") + j.type_name());
    return parse_parameter_settings(j, static_cast<int>(p.graph.fat_edges.size()),
                                    p.parameterization);
  }

  // "format" and "version": a fatgraph project this build can read.
  static Status read_format(const ObjectReader& r) {
    auto format = r.at("format");
    if (!format) return format.error();
    if (!(*format)->is_string() || (*format)->get<std::string>() != kProjectFormat)
      return invalid("not a fatgraph project: \"format\" is " + (*format)->dump() +
                     " (expected \"" + kProjectFormat + "\")");
    int version = 0;
    if (Status s = r.integer("version", version); !s) return s;
    if (version > kProjectVersion)
      return invalid("project version " + std::to_string(version) +
                     " is newer than this build of fatgraph reads (version " +
                     std::to_string(kProjectVersion) + " and older); update fatgraph");
    if (version < 1)
      return invalid("version: " + std::to_string(version) +
                     " is not a project version (expected 1)");
    return Ok{};
  }

  Status read_clips(const ObjectReader& r, Project& p) const {
    auto clips = r.array("clips");
    if (!clips) return clips.error();
    for (std::size_t c = 0; c < (*clips)->size(); ++c) {
      ProjectClip clip;
      if (Status s = read_clip((**clips)[c], index_path("clips", c), clip); !s) return s;
      p.clips.push_back(std::move(clip));
    }
    if (p.clips.empty()) return invalid("clips: a project needs at least one clip");
    long long total = 0;
    for (std::size_t c = 0; c < p.clips.size(); ++c)
      if ((total += p.clips[c].frames) > kMaxProjectFrames)
        return invalid(index_path("clips", c) + ".frames: the clips hold more than " +
                       std::to_string(kMaxProjectFrames) + " frames in all");
    return Ok{};
  }

  Status read_clip(const json& j, const std::string& where, ProjectClip& c) const {
    auto r = ObjectReader::open(
        j, where,
        {"path", "take", "frames", "scale", "source_fps", "asf", "root_scale", "mirrored"});
    if (!r) return r.error();
    std::string path;
    if (Status s = r->string("path", path); !s) return s;
    if (Status s = existing_file(path, r->path("path"), "clip file", c.path); !s) return s;
    c.path_absolute = fs::path(path).is_absolute();
    if (r->has("take")) {
      if (Status s = r->string("take", c.take); !s) return s;
      if (c.take.empty() || c.take.find('\0') != std::string::npos)
        return invalid(r->path("take") + ": expected the name of a take of the clip's file");
    }
    if (Status s = r->integer("frames", c.frames); !s) return s;
    if (c.frames <= 0) return invalid(r->path("frames") + ": expected a positive frame count");
    if (Status s = r->optional_number("scale", c.scale); !s) return s;
    if (Status s = r->optional_number("source_fps", c.source_fps); !s) return s;
    if (r->has("root_scale")) {
      if (Status s = r->number("root_scale", c.root_scale); !s) return s;
      if (!(c.root_scale >= kMinRootScale && c.root_scale <= kMaxRootScale))
        return invalid(r->path("root_scale") + ": expected a scale between 0.001 and 1000");
    }
    if (r->has("mirrored"))
      if (Status s = r->boolean("mirrored", c.mirrored); !s) return s;
    if (r->has("asf")) {
      std::string asf;
      if (Status s = r->string("asf", asf); !s) return s;
      if (!asf.empty()) {
        if (Status s = existing_file(asf, r->path("asf"), "skeleton file", c.asf); !s) return s;
        c.asf_absolute = fs::path(asf).is_absolute();
      }
    }
    return Ok{};
  }

  Status read_character(const json& j, Project& p) const {
    auto r = ObjectReader::open(j, "character", {"skeleton", "scale", "joint_map", "rest_poses"});
    if (!r) return r.error();
    if (r->has("skeleton")) {
      std::string path;
      if (Status s = r->string("skeleton", path); !s) return s;
      if (Status s = existing_file(path, r->path("skeleton"), "skeleton file", p.skeleton); !s)
        return s;
      p.skeleton_absolute = fs::path(path).is_absolute();
    }
    if (Status s = r->optional_number("scale", p.skeleton_scale); !s) return s;
    if (r->has("joint_map")) {
      auto map = r->array("joint_map");
      if (!map) return map.error();
      for (std::size_t e = 0; e < (*map)->size(); ++e) {
        const std::string where = index_path(r->path("joint_map"), e);
        const json& pair = (**map)[e];
        if (!pair.is_array() || pair.size() != 2 || !pair[0].is_string() || !pair[1].is_string())
          return invalid(where + ": expected [\"clip joint\", \"character joint\"]");
        p.joint_map.entries.push_back({pair[0].get<std::string>(), pair[1].get<std::string>(), 0});
      }
    }
    if (r->has("rest_poses")) {
      auto poses = r->array("rest_poses");
      if (!poses) return poses.error();
      for (std::size_t k = 0; k < (*poses)->size(); ++k) {
        const std::string where = index_path(r->path("rest_poses"), k);
        auto e = ObjectReader::open((**poses)[k], where, {"path", "take", "frame"});
        if (!e) return e.error();
        RestPoseRef pose;
        std::string path;
        if (Status s = e->string("path", path); !s) return s;
        if (Status s = existing_file(path, e->path("path"), "rest pose file", pose.path); !s)
          return s;
        pose.path_absolute = fs::path(path).is_absolute();
        if (e->has("take"))
          if (Status s = e->string("take", pose.take); !s) return s;
        if (Status s = e->integer("frame", pose.frame); !s) return s;
        if (pose.frame < 0)
          return invalid(e->path("frame") + ": expected a frame index, 0 or more");
        p.rest_poses.push_back(std::move(pose));
      }
    }
    return Ok{};
  }

  // "metric" and "build".
  static Status read_settings(const ObjectReader& r, Project& p) {
    auto metric = r.at("metric");
    if (!metric) return metric.error();
    auto m = ObjectReader::open(**metric, "metric", {"fps", "window", "joint_weights", "height"});
    if (!m) return m.error();
    if (Status s = m->number("fps", p.fps); !s) return s;
    // An entry of 0 (files before the entries became optional) is unset.
    if (m->has("window")) {
      int window = 0;
      if (Status s = m->integer("window", window); !s) return s;
      if (window != 0) p.window = window;
    }
    if (m->has("joint_weights")) {
      auto w = m->array("joint_weights");
      if (!w) return w.error();
      for (std::size_t i = 0; i < (*w)->size(); ++i) {
        double x = 0.0;
        if (Status s = read_double((**w)[i], index_path(m->path("joint_weights"), i), x); !s)
          return s;
        p.joint_weights.push_back(x);
      }
    }
    if (m->has("height")) {
      double height = 0.0;
      if (Status s = m->number("height", height); !s) return s;
      if (height != 0.0) p.height = height;
    }

    auto build = r.at("build");
    if (!build) return build.error();
    auto b = ObjectReader::open(**build, "build",
                                {"pose_threshold", "edge_threshold", "hubs", "min_matches",
                                 "min_gap_s", "mirror_hubs", "match_contacts"});
    if (!b) return b.error();
    if (Status s = b->number("pose_threshold", p.pose_threshold); !s) return s;
    if (Status s = b->number("edge_threshold", p.edge_threshold); !s) return s;
    if (Status s = b->integer("hubs", p.hubs); !s) return s;
    // Absent: the builder's rule. Files written before it was optional say
    // 0 for the same thing.
    if (b->has("min_matches")) {
      int min_matches = 0;
      if (Status s = b->integer("min_matches", min_matches); !s) return s;
      if (min_matches != 0) p.min_matches = min_matches;
    }
    if (b->has("mirror_hubs"))
      if (Status s = b->boolean("mirror_hubs", p.mirror_hubs); !s) return s;
    if (b->has("match_contacts"))
      if (Status s = b->boolean("match_contacts", p.match_contacts); !s) return s;
    return b->number("min_gap_s", p.min_gap_s);
  }

  Status read_hubs(const ObjectReader& r, Project& p) const {
    auto hubs = r.array("hubs");
    if (!hubs) return hubs.error();
    for (std::size_t h = 0; h < (*hubs)->size(); ++h) {
      auto hr = ObjectReader::open((**hubs)[h], index_path("hubs", h),
                                   {"base", "user_base", "matches", "added", "removed"});
      if (!hr) return hr.error();
      Hub hub;
      auto base = hr->at("base");
      if (!base) return base.error();
      if (Status s = frame(**base, hr->path("base"), hub.base); !s) return s;
      if (Status s = hr->boolean("user_base", hub.user_base); !s) return s;
      if (Status s = frame_list(*hr, "matches", true, hub.matches); !s) return s;
      if (Status s = frame_list(*hr, "added", false, hub.added); !s) return s;
      if (Status s = frame_list(*hr, "removed", false, hub.removed); !s) return s;
      p.graph.hubs.push_back(std::move(hub));
    }
    return Ok{};
  }

  Status read_edges(const ObjectReader& r, Project& p) const {
    auto edges = r.array("edges");
    if (!edges) return edges.error();
    for (std::size_t e = 0; e < (*edges)->size(); ++e) {
      auto er = ObjectReader::open((**edges)[e], index_path("edges", e),
                                   {"clip", "first", "last", "from", "to"});
      if (!er) return er.error();
      Edge edge;
      if (Status s = range(*er, edge.clip, edge.first, edge.end); !s) return s;
      if (Status s = er->integer("from", edge.from); !s) return s;
      if (Status s = er->integer("to", edge.to); !s) return s;
      p.graph.edges.push_back(edge);
    }
    return Ok{};
  }

  static Status read_fat_edges(const ObjectReader& r, Project& p) {
    auto fats = r.array("fat_edges");
    if (!fats) return fats.error();
    for (std::size_t f = 0; f < (*fats)->size(); ++f) {
      auto fr = ObjectReader::open((**fats)[f], index_path("fat_edges", f),
                                   {"name", "from", "to", "members"});
      if (!fr) return fr.error();
      FatEdge fat;
      if (fr->has("name"))
        if (Status s = fr->string("name", fat.name); !s) return s;
      if (Status s = fr->integer("from", fat.from); !s) return s;
      if (Status s = fr->integer("to", fat.to); !s) return s;
      auto members = fr->array("members");
      if (!members) return members.error();
      for (std::size_t i = 0; i < (*members)->size(); ++i) {
        int e = 0;
        if (Status s = read_int((**members)[i], index_path(fr->path("members"), i), e); !s)
          return s;
        fat.members.push_back(e);
      }
      p.graph.fat_edges.push_back(std::move(fat));
    }
    return Ok{};
  }

  Status read_assignments(const ObjectReader& r, Project& p) const {
    auto as = r.array("assignments");
    if (!as) return as.error();
    for (std::size_t a = 0; a < (*as)->size(); ++a) {
      auto ar =
          ObjectReader::open((**as)[a], index_path("assignments", a), {"edge", "alone", "with"});
      if (!ar) return ar.error();
      EdgeAssignment x;
      auto edge = ar->at("edge");
      if (!edge) return edge.error();
      auto e = ObjectReader::open(**edge, ar->path("edge"), {"clip", "first", "last"});
      if (!e) return e.error();
      if (Status s = range(*e, x.clip, x.first, x.end); !s) return s;
      if (Status s = ar->boolean("alone", x.alone); !s) return s;
      if (x.alone) {
        if (ar->has("with"))
          return invalid(ar->path("with") + ": not allowed with \"alone\": true");
      } else {
        if (!ar->has("with"))
          return invalid(ar->path("with") + ": missing (or set \"alone\": true)");
        auto w = ObjectReader::open(**ar->at("with"), ar->path("with"), {"clip", "first", "last"});
        if (!w) return w.error();
        if (Status s = range(*w, x.with_clip, x.with_first, x.with_end); !s) return s;
      }
      p.graph.assignments.push_back(x);
    }
    return Ok{};
  }

  // Where a clip or skeleton path points, absolute.
  fs::path resolve(const std::string& path) const {
    const fs::path p(path);
    return (p.is_absolute() ? p : folder_ / p).lexically_normal();
  }

  // `path` as written, resolved into `full`, and checked to name a regular file.
  Status existing_file(const std::string& path, const std::string& where, const char* what,
                       std::string& full) const {
    if (path.empty()) return invalid(where + ": empty");
    if (path.find('\0') != std::string::npos)
      return invalid(where + ": " + printable(path) + " contains a NUL byte");
    const std::string resolved = resolve(path).string();
    const std::string looked =
        " (looked for " + printable(resolved) +
        (fs::path(path).is_absolute() ? std::string(")") : ", relative to the project's folder)");
    std::error_code ec;
    const fs::file_status st = fs::status(resolved, ec);
    if (!fs::exists(st))
      return invalid(where + ": " + what + " " + printable(path) + " does not exist" + looked);
    if (fs::is_directory(st))
      return invalid(where + ": " + what + " " + printable(path) + " is a folder, not a file" +
                     looked);
    if (!fs::is_regular_file(st))
      return invalid(where + ": " + what + " " + printable(path) + " is not a regular file" +
                     looked);
    full = resolved;
    return Ok{};
  }

  Status clip_index(const json& j, const std::string& where, int& clip) const {
    int c = 0;
    if (Status s = read_int(j, where, c); !s) return s;
    if (c < 0 || c >= fr_.clips())
      return invalid(where + ": clip " + std::to_string(c) + " out of range (" +
                     std::to_string(fr_.clips()) + " clips)");
    clip = c;
    return Ok{};
  }

  // Local frame `f` of `clip` (read from `key`) as a global frame.
  Status local_to_global(int clip, const ObjectReader& r, const char* key, int& global) const {
    int f = 0;
    if (Status s = r.integer(key, f); !s) return s;
    const int frames =
        fr_.first[static_cast<std::size_t>(clip) + 1] - fr_.first[static_cast<std::size_t>(clip)];
    if (f < 0 || f >= frames)
      return invalid(r.path(key) + ": frame " + std::to_string(f) + " out of range for clip " +
                     std::to_string(clip) + " (" + std::to_string(frames) + " frames: 0.." +
                     std::to_string(frames - 1) + ")");
    global = fr_.first[static_cast<std::size_t>(clip)] + f;
    return Ok{};
  }

  // {"clip": c, "frame": f}
  Status frame(const json& j, const std::string& where, int& global) const {
    auto r = ObjectReader::open(j, where, {"clip", "frame"});
    if (!r) return r.error();
    auto clip_json = r->at("clip");
    if (!clip_json) return clip_json.error();
    int clip = 0;
    if (Status s = clip_index(**clip_json, r->path("clip"), clip); !s) return s;
    return local_to_global(clip, *r, "frame", global);
  }

  Status frame_list(const ObjectReader& r, const char* key, bool required,
                    std::vector<int>& out) const {
    if (!required && !r.has(key)) return Ok{};
    auto a = r.array(key);
    if (!a) return a.error();
    for (std::size_t i = 0; i < (*a)->size(); ++i) {
      int f = 0;
      if (Status s = frame((**a)[i], index_path(r.path(key), i), f); !s) return s;
      out.push_back(f);
    }
    return Ok{};
  }

  // {"clip": c, "first": f, "last": l} (and other keys the caller allows);
  // the file's "last" is inclusive, the range read is [first, end).
  Status range(const ObjectReader& r, int& clip, int& first, int& end) const {
    auto clip_json = r.at("clip");
    if (!clip_json) return clip_json.error();
    if (Status s = clip_index(**clip_json, r.path("clip"), clip); !s) return s;
    if (Status s = local_to_global(clip, r, "first", first); !s) return s;
    int last = 0;
    if (Status s = local_to_global(clip, r, "last", last); !s) return s;
    end = last + 1;
    return Ok{};
  }

  fs::path folder_;
  ClipFrames fr_;
  Status parameterization_ = Ok{};
};

}  // namespace

fs::path project_folder(const std::string& path) {
  std::error_code ec;
  fs::path real = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec || real.empty()) real = fs::absolute(path, ec);
  return real.parent_path().lexically_normal();
}

Result<Project> load_project(const std::string& path, FileStamp* stamp) {
  auto read = read_regular_file(path, kMaxProjectBytes, stamp);
  if (!read) {
    Error e = read.error();
    e.message = "cannot open the project file: " + e.message;
    return e;
  }
  auto with_file = [&](Error e) {
    e.file = path;
    return e;
  };
  // Our code returns its errors; this catch is for the library calls that
  // may throw (nlohmann, std::filesystem on a strange path), so none escapes.
  try {
    auto root = parse_strict_json(*read, kMaxJsonDepth);
    if (!root) return with_file(root.error());
    ProjectReader reader(project_folder(path));
    auto p = reader.read(*root);
    if (!p) return with_file(p.error());
    if (Status s = check_project(*p, reader.parameterization()); !s) return with_file(s.error());
    return p;
  } catch (const std::exception& e) {
    return Error{path, 0, e.what()};
  }
}

}  // namespace fg
