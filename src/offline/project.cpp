#include "fatgraph/offline/project.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/offline/parameter_settings.h"

namespace fg {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// Thrown inside this file only, by the readers below, and turned into an
// Error by load_project(); nothing escapes the public functions.
struct Invalid {
  std::string message;
};

[[noreturn]] void invalid(std::string message) { throw Invalid{std::move(message)}; }

std::string join_path(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}
std::string index_path(const std::string& where, std::size_t i) {
  return where + "[" + std::to_string(i) + "]";
}

std::string clip_stem(const ProjectClip& clip) { return fs::path(clip.path).stem().string(); }

bool is_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}
bool parse_int(std::string_view s, int& out) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

// Length of the UTF-8 sequence starting at s[i], or 0 when it is not one.
std::size_t utf8_sequence(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c == 0xE0)
    n = 3, lo = 0xA0;
  else if (c >= 0xE1 && c <= 0xEC)
    n = 3;
  else if (c == 0xED)
    n = 3, hi = 0x9F;  // no UTF-16 surrogates
  else if (c >= 0xEE && c <= 0xEF)
    n = 3;
  else if (c == 0xF0)
    n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3)
    n = 4;
  else if (c == 0xF4)
    n = 4, hi = 0x8F;
  else
    return 0;
  if (i + n > s.size() || b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

// A user's string quoted for a one-line message: bytes that are not UTF-8
// text escaped, and long strings cut.
std::string printable(std::string_view s) {
  constexpr std::size_t kMax = 120;
  std::string out = "'";
  std::size_t i = 0;
  for (; i < s.size() && out.size() < kMax;) {
    const std::size_t n = utf8_sequence(s, i);
    const auto c = static_cast<unsigned char>(s[i]);
    if (n == 0 || c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  if (i < s.size())
    out += "...' (" + std::to_string(s.size()) + " bytes)";
  else
    out += "'";
  return out;
}

// A JSON object with a fixed set of keys: unknown keys are refused (they are
// usually typos of a real one), missing required keys named.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string where, std::initializer_list<const char*> keys)
      : j_(j), where_(std::move(where)) {
    if (!j.is_object())
      invalid((where_.empty() ? std::string("the file") : where_) + ": expected an object, got " +
              j.type_name());
    for (const auto& item : j.items()) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; }) !=
          keys.end())
        continue;
      std::string known;
      for (const char* k : keys) known += std::string(known.empty() ? "" : ", ") + k;
      invalid(join_path(where_, item.key()) + ": unknown key (expected one of: " + known + ")");
    }
  }

  const std::string& where() const { return where_; }
  std::string path(const char* key) const { return join_path(where_, key); }
  bool has(const char* key) const { return j_.contains(key); }

  const json& at(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) invalid(path(key) + ": missing");
    return *it;
  }

  const json& array(const char* key) const {
    const json& v = at(key);
    if (!v.is_array()) invalid(path(key) + ": expected an array, got " + v.type_name());
    return v;
  }

  std::string string(const char* key) const {
    const json& v = at(key);
    if (!v.is_string()) invalid(path(key) + ": expected a string, got " + v.type_name());
    return v.get<std::string>();
  }

  bool boolean(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    const json& v = at(key);
    if (!v.is_boolean()) invalid(path(key) + ": expected true or false, got " + v.type_name());
    return v.get<bool>();
  }

  int integer(const char* key) const { return as_int(at(key), path(key)); }
  double number(const char* key) const { return as_double(at(key), path(key)); }

  static int as_int(const json& v, const std::string& where) {
    if (!v.is_number_integer()) {
      if (v.is_number()) invalid(where + ": expected an integer, got " + v.dump());
      invalid(where + ": expected an integer, got " + v.type_name());
    }
    if (v.is_number_unsigned()) {
      if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
        invalid(where + ": " + v.dump() + " is too large");
      return static_cast<int>(v.get<std::uint64_t>());
    }
    const auto x = v.get<std::int64_t>();
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
      invalid(where + ": " + v.dump() + " is out of range");
    return static_cast<int>(x);
  }

  static double as_double(const json& v, const std::string& where) {
    // JSON has no NaN or infinity; a NaN written by some other tool shows up
    // as null, an overflowing literal as infinity.
    if (!v.is_number()) invalid(where + ": expected a number, got " + v.type_name());
    const double x = v.get<double>();
    if (!std::isfinite(x)) invalid(where + ": expected a finite number");
    return x;
  }

 private:
  const json& j_;
  std::string where_;
};

// ---- In-memory checks ---------------------------------------------------

struct Frames {
  std::vector<int> first;  // clip_first_frames
  int total() const { return first.back(); }
  int clips() const { return static_cast<int>(first.size()) - 1; }
  int clip_of(int f) const {
    const auto it = std::upper_bound(first.begin(), first.end(), f);
    return static_cast<int>(it - first.begin()) - 1;
  }
};

std::string describe(const Project& p, const Frames& fr, int f) {
  if (f < 0 || f >= fr.total()) return "frame " + std::to_string(f);
  return format_frame_ref(p, f);
}

bool is_finite_positive(double x) { return std::isfinite(x) && x > 0.0; }
bool in_rate_range(double fps) { return fps > 0.0 && fps <= 10000.0; }

// Bounds of the metric: outside them distances overflow to infinity and NaN.
constexpr double kMinHeight = 1e-3, kMaxHeight = 1e3, kMaxJointWeight = 1e6;
// What a project file may be: its size, and how deep its JSON nests.
constexpr std::uint64_t kMaxProjectBytes = 256ull << 20;
constexpr int kMaxJsonDepth = 64;
// Every global frame, and their count, must fit an int.
constexpr long long kMaxProjectFrames = std::numeric_limits<int>::max() - 1;

void check_frame(const Frames& fr, int f, const std::string& where) {
  if (f < 0 || f >= fr.total())
    invalid(where + ": frame " + std::to_string(f) + " is outside the corpus (global frames 0.." +
            std::to_string(fr.total() - 1) + ")");
}

void check_sorted_unique(const std::vector<int>& v, const Frames& fr, const std::string& where) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    check_frame(fr, v[i], index_path(where, i));
    if (i > 0 && v[i] <= v[i - 1])
      invalid(index_path(where, i) + ": frames must be in increasing order without repeats");
  }
}

void check_clip_range(const Project& p, const Frames& fr, int clip, int first, int last,
                      const std::string& where) {
  if (clip < 0 || clip >= fr.clips())
    invalid(where + ": clip " + std::to_string(clip) + " out of range (" +
            std::to_string(fr.clips()) + " clips)");
  const int lo = fr.first[static_cast<std::size_t>(clip)],
            hi = fr.first[static_cast<std::size_t>(clip) + 1];
  if (first < lo || first >= hi || last < lo || last >= hi)
    invalid(where + ": frames " + std::to_string(first) + ".." + std::to_string(last) +
            " are not inside clip " + std::to_string(clip) + " (" +
            clip_stem(p.clips[static_cast<std::size_t>(clip)]) + ", global frames " +
            std::to_string(lo) + ".." + std::to_string(hi - 1) + ")");
  if (first >= last) invalid(where + ": first frame must come before last frame");
}

void check_text(const std::string& text, const std::string& where) {
  if (!valid_utf8(text))
    invalid(where + ": " + printable(text) +
            " is not valid UTF-8 (a project is JSON text; rename it with UTF-8 characters)");
}

void validate(const Project& p) {
  if (p.clips.empty()) invalid("clips: a project needs at least one clip");
  long long total = 0;
  for (std::size_t c = 0; c < p.clips.size(); ++c) {
    const ProjectClip& clip = p.clips[c];
    const std::string where = index_path("clips", c);
    if (clip.path.empty()) invalid(where + ".path: empty");
    check_text(clip.path, where + ".path");
    check_text(clip.asf, where + ".asf");
    if (clip.frames <= 0) invalid(where + ".frames: expected a positive frame count");
    total += clip.frames;
    if (total > kMaxProjectFrames)
      invalid(where + ".frames: the clips hold more than " + std::to_string(kMaxProjectFrames) +
              " frames in all");
    if (clip.scale && !(*clip.scale >= kMinImportScale && *clip.scale <= kMaxImportScale))
      invalid(where + ".scale: expected metres per file unit between 1e-6 and 1e6");
    if (clip.source_fps && !in_rate_range(*clip.source_fps))
      invalid(where + ".source_fps: expected a frame rate in (0, 10000]");
    if (!(clip.root_scale == 0.0 ||
          (clip.root_scale >= kMinRootScale && clip.root_scale <= kMaxRootScale)))
      invalid(where + ".root_scale: expected a scale between 0.001 and 1000");
  }
  check_text(p.skeleton, "character.skeleton");
  if (p.skeleton_scale &&
      !(*p.skeleton_scale >= kMinImportScale && *p.skeleton_scale <= kMaxImportScale))
    invalid("character.scale: expected metres per file unit between 1e-6 and 1e6");
  if (p.skeleton_scale && p.skeleton.empty())
    invalid("character.scale: given without character.skeleton");
  for (std::size_t e = 0; e < p.joint_map.entries.size(); ++e) {
    check_text(p.joint_map.entries[e].clip_name, index_path("character.joint_map", e) + "[0]");
    check_text(p.joint_map.entries[e].character_name, index_path("character.joint_map", e) + "[1]");
  }
  if (Status m = validate_joint_map(p.joint_map); !m)
    invalid("character.joint_map: " + m.error().message);
  if (!in_rate_range(p.fps)) invalid("metric.fps: expected a frame rate in (0, 10000]");
  if (p.window < 0 || p.window > kMaxWindowFrames)
    invalid("metric.window: expected 0 (automatic) or a frame count up to " +
            std::to_string(kMaxWindowFrames));
  for (std::size_t j = 0; j < p.joint_weights.size(); ++j)
    if (!(p.joint_weights[j] >= 0.0 && p.joint_weights[j] <= kMaxJointWeight))
      invalid(index_path("metric.joint_weights", j) + ": expected a weight between 0 and 1e6");
  if (!(p.height == 0.0 || (p.height >= kMinHeight && p.height <= kMaxHeight)))
    invalid("metric.height: expected 0 (measured) or a height between 0.001 and 1000 metres");
  if (!is_finite_positive(p.pose_threshold))
    invalid("build.pose_threshold: expected a positive threshold");
  if (!is_finite_positive(p.edge_threshold))
    invalid("build.edge_threshold: expected a positive threshold");
  if (p.hubs < 0 || p.hubs > kMaxAutomaticHubs)
    invalid("build.hubs: expected 0 (automatic) or a count up to " +
            std::to_string(kMaxAutomaticHubs));
  if (p.min_matches < 0) invalid("build.min_matches: expected 0 (default) or a positive count");
  if (!(p.min_gap_s >= 0.0 && p.min_gap_s <= kMaxMinGapSeconds))
    invalid("build.min_gap_s: expected a duration between 0 and " +
            std::to_string(static_cast<int>(kMaxMinGapSeconds)) + " seconds");
  for (std::size_t f = 0; f < p.graph.fat_edges.size(); ++f)
    check_text(p.graph.fat_edges[f].name, index_path("fat_edges", f) + ".name");
  if (!p.parameterization.is_object())
    invalid(std::string("parameterization: expected an object, got ") +
            p.parameterization.type_name());
  ParameterSettings settings;
  if (std::string m = parse_parameter_settings(
          p.parameterization, static_cast<int>(p.graph.fat_edges.size()), settings);
      !m.empty())
    invalid(m);

  Frames fr{clip_first_frames(p)};
  const FatGraph& g = p.graph;
  const int hub_count = static_cast<int>(g.hubs.size());
  for (std::size_t h = 0; h < g.hubs.size(); ++h) {
    const Hub& hub = g.hubs[h];
    const std::string where = index_path("hubs", h);
    check_frame(fr, hub.base, where + ".base");
    check_sorted_unique(hub.matches, fr, where + ".matches");
    check_sorted_unique(hub.added, fr, where + ".added");
    check_sorted_unique(hub.removed, fr, where + ".removed");
    auto in_matches = [&](int f) {
      return std::binary_search(hub.matches.begin(), hub.matches.end(), f);
    };
    if (!in_matches(hub.base))
      invalid(where + ".matches: must hold the base frame " + describe(p, fr, hub.base));
    for (std::size_t i = 0; i < hub.added.size(); ++i)
      if (!in_matches(hub.added[i]))
        invalid(index_path(where + ".added", i) + ": " + describe(p, fr, hub.added[i]) +
                " was added by hand but is not among the matches");
    for (std::size_t i = 0; i < hub.removed.size(); ++i)
      if (in_matches(hub.removed[i]))
        invalid(index_path(where + ".removed", i) + ": " + describe(p, fr, hub.removed[i]) +
                " was removed by hand but is still among the matches");
    for (std::size_t o = 0; o < h; ++o)
      if (g.hubs[o].base == hub.base)
        invalid(where + ".base: " + describe(p, fr, hub.base) + " is also the base of hubs[" +
                std::to_string(o) + "]");
  }
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& edge = g.edges[e];
    const std::string where = index_path("edges", e);
    check_clip_range(p, fr, edge.clip, edge.first, edge.last, where);
    for (const auto& [hub, frame, name] :
         {std::tuple{edge.from, edge.first, "from"}, std::tuple{edge.to, edge.last, "to"}}) {
      if (hub < 0 || hub >= hub_count)
        invalid(join_path(where, name) + ": hub " + std::to_string(hub) + " out of range (" +
                std::to_string(hub_count) + " hubs)");
      const auto& m = g.hubs[static_cast<std::size_t>(hub)].matches;
      if (!std::binary_search(m.begin(), m.end(), frame))
        invalid(where + ": " + (std::string(name) == "from" ? "first" : "last") + " frame " +
                describe(p, fr, frame) + " is not a match of hub " + std::to_string(hub));
    }
  }
  std::vector<int> owner(g.edges.size(), -1);
  for (std::size_t f = 0; f < g.fat_edges.size(); ++f) {
    const FatEdge& fat = g.fat_edges[f];
    const std::string where = index_path("fat_edges", f);
    for (const auto& [hub, name] : {std::pair{fat.from, "from"}, std::pair{fat.to, "to"}})
      if (hub < 0 || hub >= hub_count)
        invalid(join_path(where, name) + ": hub " + std::to_string(hub) + " out of range (" +
                std::to_string(hub_count) + " hubs)");
    if (fat.members.empty()) invalid(where + ".members: a fat edge needs at least one edge");
    for (std::size_t i = 0; i < fat.members.size(); ++i) {
      const int e = fat.members[i];
      const std::string mw = index_path(where + ".members", i);
      if (e < 0 || e >= static_cast<int>(g.edges.size()))
        invalid(mw + ": edge " + std::to_string(e) + " out of range (" +
                std::to_string(g.edges.size()) + " edges)");
      const Edge& edge = g.edges[static_cast<std::size_t>(e)];
      if (edge.from != fat.from || edge.to != fat.to)
        invalid(mw + ": edge " + std::to_string(e) + " joins hubs " + std::to_string(edge.from) +
                " -> " + std::to_string(edge.to) + " but the fat edge joins " +
                std::to_string(fat.from) + " -> " + std::to_string(fat.to));
      int& o = owner[static_cast<std::size_t>(e)];
      if (o == static_cast<int>(f))
        invalid(mw + ": edge " + std::to_string(e) + " is listed twice");
      if (o >= 0)
        invalid(mw + ": edge " + std::to_string(e) + " is already a member of fat_edges[" +
                std::to_string(o) + "]");
      o = static_cast<int>(f);
    }
  }
  for (std::size_t a = 0; a < g.assignments.size(); ++a) {
    const EdgeAssignment& as = g.assignments[a];
    const std::string where = index_path("assignments", a);
    check_clip_range(p, fr, as.clip, as.first, as.last, where + ".edge");
    if (!as.alone)
      check_clip_range(p, fr, as.with_clip, as.with_first, as.with_last, where + ".with");
  }
}

// ---- Writing ------------------------------------------------------------

std::string relative_to(const std::string& path, const fs::path& folder) {
  const fs::path abs = fs::absolute(path).lexically_normal();
  // The clip's folder with symlinks resolved, as project_folder() resolves
  // the project's (the clip itself may stay a link).
  std::error_code ec;
  fs::path real = fs::weakly_canonical(abs.parent_path(), ec) / abs.filename();
  if (ec) real = abs;
  const fs::path rel = real.lexically_relative(folder);
  return rel.empty() ? abs.generic_string() : rel.generic_string();
}

std::string file_path(const std::string& path, bool absolute, const fs::path& folder) {
  return absolute ? fs::absolute(path).lexically_normal().generic_string()
                  : relative_to(path, folder);
}

ordered_json frame_json(const Frames& fr, int f) {
  const int c = fr.clip_of(f);
  return ordered_json{{"clip", c}, {"frame", f - fr.first[static_cast<std::size_t>(c)]}};
}

ordered_json frames_json(const Frames& fr, const std::vector<int>& v) {
  ordered_json a = ordered_json::array();
  for (int f : v) a.push_back(frame_json(fr, f));
  return a;
}

ordered_json range_json(const Frames& fr, int clip, int first, int last) {
  const int base = fr.first[static_cast<std::size_t>(clip)];
  return ordered_json{{"clip", clip}, {"first", first - base}, {"last", last - base}};
}

ordered_json to_json(const Project& p, const fs::path& folder) {
  const Frames fr{clip_first_frames(p)};
  ordered_json j;
  j["format"] = kProjectFormat;
  j["version"] = kProjectVersion;
  ordered_json clips = ordered_json::array();
  for (const ProjectClip& c : p.clips) {
    ordered_json cj{{"path", file_path(c.path, c.path_absolute, folder)}, {"frames", c.frames}};
    if (c.scale) cj["scale"] = *c.scale;
    if (c.source_fps) cj["source_fps"] = *c.source_fps;
    if (!c.asf.empty()) cj["asf"] = file_path(c.asf, c.asf_absolute, folder);
    if (c.root_scale > 0.0) cj["root_scale"] = c.root_scale;
    clips.push_back(std::move(cj));
  }
  if (!p.skeleton.empty() || !p.joint_map.empty()) {
    ordered_json character = ordered_json::object();
    if (!p.skeleton.empty())
      character["skeleton"] = file_path(p.skeleton, p.skeleton_absolute, folder);
    if (p.skeleton_scale) character["scale"] = *p.skeleton_scale;
    ordered_json map = ordered_json::array();
    for (const JointMapEntry& e : p.joint_map.entries)
      map.push_back(ordered_json::array({e.clip_name, e.character_name}));
    if (!map.empty()) character["joint_map"] = std::move(map);
    j["character"] = std::move(character);
  }
  j["clips"] = std::move(clips);
  j["metric"] = {{"fps", p.fps},
                 {"window", p.window},
                 {"joint_weights", p.joint_weights},
                 {"height", p.height}};
  j["build"] = {{"pose_threshold", p.pose_threshold},
                {"edge_threshold", p.edge_threshold},
                {"hubs", p.hubs},
                {"min_matches", p.min_matches},
                {"min_gap_s", p.min_gap_s}};
  ordered_json hubs = ordered_json::array();
  for (const Hub& h : p.graph.hubs)
    hubs.push_back({{"base", frame_json(fr, h.base)},
                    {"user_base", h.user_base},
                    {"matches", frames_json(fr, h.matches)},
                    {"added", frames_json(fr, h.added)},
                    {"removed", frames_json(fr, h.removed)}});
  j["hubs"] = std::move(hubs);
  ordered_json edges = ordered_json::array();
  for (const Edge& e : p.graph.edges) {
    ordered_json ej = range_json(fr, e.clip, e.first, e.last);
    ej["from"] = e.from;
    ej["to"] = e.to;
    edges.push_back(std::move(ej));
  }
  j["edges"] = std::move(edges);
  ordered_json fats = ordered_json::array();
  for (const FatEdge& f : p.graph.fat_edges)
    fats.push_back({{"name", f.name}, {"from", f.from}, {"to", f.to}, {"members", f.members}});
  j["fat_edges"] = std::move(fats);
  ordered_json assignments = ordered_json::array();
  for (const EdgeAssignment& a : p.graph.assignments) {
    ordered_json aj{{"edge", range_json(fr, a.clip, a.first, a.last)}, {"alone", a.alone}};
    if (!a.alone) aj["with"] = range_json(fr, a.with_clip, a.with_first, a.with_last);
    assignments.push_back(std::move(aj));
  }
  j["assignments"] = std::move(assignments);
  j["parameterization"] = ordered_json::parse(p.parameterization.dump());
  return j;
}

// One line, with a space after ':' and ','.
std::string flat(const ordered_json& j) {
  if (!j.is_structured()) return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
  std::string out = j.is_array() ? "[" : "{";
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!first) out += ", ";
    first = false;
    if (j.is_object()) out += flat(ordered_json(it.key())) + ": ";
    out += flat(*it);
  }
  return out + (j.is_array() ? "]" : "}");
}

// Indented JSON that stays short: a value that fits the line is written on
// one line, arrays of short items are packed, and only the rest is expanded.
void write_pretty(std::string& out, const ordered_json& j, int indent) {
  constexpr std::size_t kWidth = 100;
  const std::string one_line = flat(j);
  if (!j.is_structured() || j.empty() ||
      one_line.size() + static_cast<std::size_t>(indent) <= kWidth) {
    out += one_line;
    return;
  }
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  // An array whose items each fit a line is packed, several items a line.
  const bool packed = j.is_array() && std::all_of(j.begin(), j.end(), [&](const ordered_json& v) {
                        return flat(v).size() + static_cast<std::size_t>(indent) + 3 <= kWidth;
                      });
  if (packed) {
    out += "[\n" + pad;
    std::size_t column = pad.size();
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string item = flat(j[i]) + (i + 1 < j.size() ? "," : "");
      if (column > pad.size() && column + 1 + item.size() > kWidth) {
        out += "\n" + pad;
        column = pad.size();
      } else if (column > pad.size()) {
        out += " ";
        ++column;
      }
      out += item;
      column += item.size();
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
    return;
  }
  out += j.is_array() ? "[\n" : "{\n";
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    out += pad;
    if (j.is_object()) out += flat(ordered_json(it.key())) + ": ";
    write_pretty(out, *it, indent + 2);
    out += i + 1 < j.size() ? ",\n" : "\n";
  }
  out += std::string(static_cast<std::size_t>(indent), ' ') + (j.is_array() ? "]" : "}");
}

// ---- Reading ------------------------------------------------------------

// Line (1-based) of byte `byte` (1-based, as nlohmann counts) in `text`.
int line_of_byte(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(text.size(), byte > 0 ? byte - 1 : 0);
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

// nlohmann's message without its "[json.exception...] parse error at line
// L, column C: " prefix (we give the line ourselves).
std::string parse_message(const std::string& what) {
  std::string m = what;
  if (const auto b = m.find("] "); b != std::string::npos && m.rfind("[json.exception", 0) == 0)
    m = m.substr(b + 2);
  if (m.rfind("parse error", 0) == 0) {
    if (const auto c = m.find(": "); c != std::string::npos) m = m.substr(c + 2);
  }
  return m;
}

// The folder clip paths are relative to: that of the real file, so that a
// project reached through a symlink finds its clips beside its target.
fs::path project_folder(const std::string& path) {
  std::error_code ec;
  fs::path real = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec || real.empty()) real = fs::absolute(path, ec);
  return real.parent_path().lexically_normal();
}

// JSON the project may hold: nesting at most kMaxJsonDepth deep (deeper
// input would make every recursive step slow or overflow the stack) and no
// key twice in one object (JSON readers differ on which one wins).
json::parser_callback_t strict_json_callback() {
  auto keys = std::make_shared<std::vector<std::set<std::string>>>();
  return [keys](int depth, json::parse_event_t event, json& parsed) {
    if (depth > kMaxJsonDepth)
      invalid("nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
    if (event == json::parse_event_t::object_start) {
      keys->emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      if (!keys->empty()) keys->pop_back();
    } else if (event == json::parse_event_t::key && !keys->empty()) {
      const std::string& k = parsed.get_ref<const std::string&>();
      if (!keys->back().insert(k).second)
        invalid("the key " + printable(k) + " appears twice in one object");
    }
    return true;
  };
}

class ProjectReader {
 public:
  explicit ProjectReader(fs::path folder) : folder_(std::move(folder)) {}

  Project read(const json& root) {
    ObjectReader r(root, "",
                   {"format", "version", "character", "clips", "metric", "build", "hubs", "edges",
                    "fat_edges", "assignments", "parameterization"});
    {
      const json& format = r.at("format");
      if (!format.is_string() || format.get<std::string>() != kProjectFormat)
        invalid("not a fatgraph project: \"format\" is " + format.dump() + " (expected \"" +
                kProjectFormat + "\")");
    }
    const int version = r.integer("version");
    if (version > kProjectVersion)
      invalid("project version " + std::to_string(version) +
              " is newer than this build of fatgraph reads (version " +
              std::to_string(kProjectVersion) + " and older); update fatgraph");
    if (version < 1)
      invalid("version: " + std::to_string(version) + " is not a project version (expected 1)");

    Project p;
    const json& clips = r.array("clips");
    for (std::size_t c = 0; c < clips.size(); ++c)
      p.clips.push_back(read_clip(clips[c], index_path("clips", c)));
    if (p.clips.empty()) invalid("clips: a project needs at least one clip");
    long long total = 0;
    for (std::size_t c = 0; c < p.clips.size(); ++c)
      if ((total += p.clips[c].frames) > kMaxProjectFrames)
        invalid(index_path("clips", c) + ".frames: the clips hold more than " +
                std::to_string(kMaxProjectFrames) + " frames in all");
    fr_.first = clip_first_frames(p);
    if (r.has("character")) read_character(r.at("character"), p);

    {
      ObjectReader m(r.at("metric"), "metric", {"fps", "window", "joint_weights", "height"});
      p.fps = m.number("fps");
      p.window = m.integer("window");
      if (m.has("joint_weights")) {
        const json& w = m.array("joint_weights");
        for (std::size_t i = 0; i < w.size(); ++i)
          p.joint_weights.push_back(
              ObjectReader::as_double(w[i], index_path(m.path("joint_weights"), i)));
      }
      p.height = m.number("height");
    }
    {
      ObjectReader b(r.at("build"), "build",
                     {"pose_threshold", "edge_threshold", "hubs", "min_matches", "min_gap_s"});
      p.pose_threshold = b.number("pose_threshold");
      p.edge_threshold = b.number("edge_threshold");
      p.hubs = b.integer("hubs");
      p.min_matches = b.integer("min_matches");
      p.min_gap_s = b.number("min_gap_s");
    }

    const json& hubs = r.array("hubs");
    for (std::size_t h = 0; h < hubs.size(); ++h) {
      const std::string where = index_path("hubs", h);
      ObjectReader hr(hubs[h], where, {"base", "user_base", "matches", "added", "removed"});
      Hub hub;
      hub.base = frame(hr.at("base"), hr.path("base"));
      hub.user_base = hr.boolean("user_base", false);
      hub.matches = frame_list(hr, "matches", true);
      hub.added = frame_list(hr, "added", false);
      hub.removed = frame_list(hr, "removed", false);
      p.graph.hubs.push_back(std::move(hub));
    }
    const json& edges = r.array("edges");
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const std::string where = index_path("edges", e);
      ObjectReader er(edges[e], where, {"clip", "first", "last", "from", "to"});
      Edge edge;
      range(er, edge.clip, edge.first, edge.last);
      edge.from = er.integer("from");
      edge.to = er.integer("to");
      p.graph.edges.push_back(edge);
    }
    const json& fats = r.array("fat_edges");
    for (std::size_t f = 0; f < fats.size(); ++f) {
      const std::string where = index_path("fat_edges", f);
      ObjectReader fr(fats[f], where, {"name", "from", "to", "members"});
      FatEdge fat;
      if (fr.has("name")) fat.name = fr.string("name");
      fat.from = fr.integer("from");
      fat.to = fr.integer("to");
      const json& members = fr.array("members");
      for (std::size_t i = 0; i < members.size(); ++i)
        fat.members.push_back(ObjectReader::as_int(members[i], index_path(fr.path("members"), i)));
      p.graph.fat_edges.push_back(std::move(fat));
    }
    if (r.has("assignments")) {
      const json& as = r.array("assignments");
      for (std::size_t a = 0; a < as.size(); ++a) {
        const std::string where = index_path("assignments", a);
        ObjectReader ar(as[a], where, {"edge", "alone", "with"});
        EdgeAssignment x;
        {
          ObjectReader e(ar.at("edge"), ar.path("edge"), {"clip", "first", "last"});
          range(e, x.clip, x.first, x.last);
        }
        x.alone = ar.boolean("alone", false);
        if (x.alone) {
          if (ar.has("with")) invalid(ar.path("with") + ": not allowed with \"alone\": true");
        } else {
          if (!ar.has("with")) invalid(ar.path("with") + ": missing (or set \"alone\": true)");
          ObjectReader w(ar.at("with"), ar.path("with"), {"clip", "first", "last"});
          range(w, x.with_clip, x.with_first, x.with_last);
        }
        p.graph.assignments.push_back(x);
      }
    }
    if (r.has("parameterization")) p.parameterization = r.at("parameterization");
    p.graph.pose_threshold = p.pose_threshold;
    p.graph.edge_threshold = p.edge_threshold;
    return p;
  }

  // Where a clip or skeleton path points, absolute.
  fs::path resolve(const std::string& path) const {
    const fs::path p(path);
    return (p.is_absolute() ? p : folder_ / p).lexically_normal();
  }

 private:
  ProjectClip read_clip(const json& j, const std::string& where) {
    ObjectReader r(j, where, {"path", "frames", "scale", "source_fps", "asf", "root_scale"});
    ProjectClip c;
    const std::string path = r.string("path");
    c.path = existing_file(path, r.path("path"), "clip file");
    c.path_absolute = fs::path(path).is_absolute();
    c.frames = r.integer("frames");
    if (c.frames <= 0) invalid(r.path("frames") + ": expected a positive frame count");
    if (r.has("scale")) c.scale = r.number("scale");
    if (r.has("source_fps")) c.source_fps = r.number("source_fps");
    if (r.has("root_scale")) {
      c.root_scale = r.number("root_scale");
      if (!(c.root_scale >= kMinRootScale && c.root_scale <= kMaxRootScale))
        invalid(r.path("root_scale") + ": expected a scale between 0.001 and 1000");
    }
    if (r.has("asf")) {
      const std::string asf = r.string("asf");
      if (!asf.empty()) {
        c.asf = existing_file(asf, r.path("asf"), "skeleton file");
        c.asf_absolute = fs::path(asf).is_absolute();
      }
    }
    return c;
  }

  void read_character(const json& j, Project& p) {
    ObjectReader r(j, "character", {"skeleton", "scale", "joint_map"});
    if (r.has("skeleton")) {
      const std::string path = r.string("skeleton");
      p.skeleton = existing_file(path, r.path("skeleton"), "skeleton file");
      p.skeleton_absolute = fs::path(path).is_absolute();
    }
    if (r.has("scale")) p.skeleton_scale = r.number("scale");
    if (r.has("joint_map")) {
      const json& map = r.array("joint_map");
      for (std::size_t e = 0; e < map.size(); ++e) {
        const std::string where = index_path(r.path("joint_map"), e);
        const json& pair = map[e];
        if (!pair.is_array() || pair.size() != 2 || !pair[0].is_string() || !pair[1].is_string())
          invalid(where + ": expected [\"clip joint\", \"character joint\"]");
        p.joint_map.entries.push_back({pair[0].get<std::string>(), pair[1].get<std::string>(), 0});
      }
    }
  }

  // `path` as written, resolved, and checked to name a regular file.
  std::string existing_file(const std::string& path, const std::string& where,
                            const char* what) const {
    if (path.empty()) invalid(where + ": empty");
    if (path.find('\0') != std::string::npos)
      invalid(where + ": " + printable(path) + " contains a NUL byte");
    const std::string full = resolve(path).string();
    const std::string looked =
        " (looked for " + printable(full) +
        (fs::path(path).is_absolute() ? std::string(")") : ", relative to the project's folder)");
    std::error_code ec;
    const fs::file_status st = fs::status(full, ec);
    if (!fs::exists(st))
      invalid(where + ": " + what + " " + printable(path) + " does not exist" + looked);
    if (fs::is_directory(st))
      invalid(where + ": " + what + " " + printable(path) + " is a folder, not a file" + looked);
    if (!fs::is_regular_file(st))
      invalid(where + ": " + what + " " + printable(path) + " is not a regular file" + looked);
    return full;
  }

  int clip_index(const json& j, const std::string& where) const {
    const int c = ObjectReader::as_int(j, where);
    if (c < 0 || c >= fr_.clips())
      invalid(where + ": clip " + std::to_string(c) + " out of range (" +
              std::to_string(fr_.clips()) + " clips)");
    return c;
  }

  int local_to_global(int clip, int f, const std::string& where) const {
    const int frames =
        fr_.first[static_cast<std::size_t>(clip) + 1] - fr_.first[static_cast<std::size_t>(clip)];
    if (f < 0 || f >= frames)
      invalid(where + ": frame " + std::to_string(f) + " out of range for clip " +
              std::to_string(clip) + " (" + std::to_string(frames) + " frames: 0.." +
              std::to_string(frames - 1) + ")");
    return fr_.first[static_cast<std::size_t>(clip)] + f;
  }

  int frame(const json& j, const std::string& where) const {
    ObjectReader r(j, where, {"clip", "frame"});
    const int c = clip_index(r.at("clip"), r.path("clip"));
    return local_to_global(c, r.integer("frame"), r.path("frame"));
  }

  std::vector<int> frame_list(const ObjectReader& r, const char* key, bool required) const {
    std::vector<int> out;
    if (!required && !r.has(key)) return out;
    const json& a = r.array(key);
    for (std::size_t i = 0; i < a.size(); ++i)
      out.push_back(frame(a[i], index_path(r.path(key), i)));
    return out;
  }

  void range(const ObjectReader& r, int& clip, int& first, int& last) const {
    clip = clip_index(r.at("clip"), r.path("clip"));
    first = local_to_global(clip, r.integer("first"), r.path("first"));
    last = local_to_global(clip, r.integer("last"), r.path("last"));
  }

  fs::path folder_;
  Frames fr_;
};

}  // namespace

std::vector<int> clip_first_frames(const Project& project) {
  std::vector<int> first{0};
  for (const ProjectClip& c : project.clips) first.push_back(first.back() + std::max(0, c.frames));
  return first;
}

Status validate_project(const Project& project, const std::string& file) {
  try {
    validate(project);
  } catch (const Invalid& e) {
    return Error{file, 0, e.message};
  }
  return Ok{};
}

Status save_project(const std::string& path, const Project& project,
                    const FileStamp* unchanged_since) {
  if (auto st = validate_project(project, path); !st) return st;
  std::string text;
  try {
    write_pretty(text, to_json(project, project_folder(path)), 0);
  } catch (const std::exception& e) {  // filesystem or JSON failure: report, never throw
    return Error{path, 0, std::string("cannot write the project: ") + e.what()};
  }
  text += "\n";
  return write_file_atomically(
      path,
      [&](std::ostream& out) -> std::string {
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        return {};
      },
      unchanged_since);
}

Result<Project> load_project(const std::string& path, FileStamp* stamp) {
  auto read = read_regular_file(path, kMaxProjectBytes, stamp);
  if (!read) {
    Error e = read.error();
    e.message = "cannot open the project file: " + e.message;
    return e;
  }
  const std::string& text = *read;
  json root;
  try {
    root = json::parse(text, strict_json_callback());
  } catch (const Invalid& e) {
    return Error{path, 0, "not valid JSON: " + e.message};
  } catch (const json::parse_error& e) {
    return Error{path, line_of_byte(text, e.byte), "not valid JSON: " + parse_message(e.what())};
  } catch (
      const json::exception& e) {  // e.g. out_of_range.406, a number literal too large for a double
    return Error{path, 0, "not valid JSON: " + parse_message(e.what())};
  }
  try {
    ProjectReader reader(project_folder(path));
    Project p = reader.read(root);
    validate(p);
    return p;
  } catch (const Invalid& e) {
    return Error{path, 0, e.message};
  } catch (const std::exception& e) {  // e.g. a filesystem error on a strange path
    return Error{path, 0, e.what()};
  }
}

ImportOptions clip_import_options(const Project& project, const ProjectClip& clip) {
  ImportOptions o;
  o.scale = clip.scale;
  o.fps = project.fps;
  o.source_fps = clip.source_fps;
  o.asf_path = clip.asf;
  return o;
}

Result<std::vector<Motion>> import_project_clips(const Project& project,
                                                 const std::function<void(double)>& progress) {
  std::vector<Motion> out;
  out.reserve(project.clips.size());
  for (std::size_t c = 0; c < project.clips.size(); ++c) {
    const ProjectClip& clip = project.clips[c];
    auto m = import_motion(clip.path, clip_import_options(project, clip));
    if (!m) return m.error();
    if (clip.frames > 0 && m->motion.frame_count != clip.frames) {
      std::ostringstream msg;
      msg << "gives " << m->motion.frame_count << " frames at " << project.fps
          << " fps but the project (clip " << c << ") was built with " << clip.frames
          << "; the file changed since the build (build the project again)";
      return Error{clip.path, 0, msg.str()};
    }
    out.push_back(std::move(m->motion));
    if (progress) progress(static_cast<double>(c + 1) / static_cast<double>(project.clips.size()));
  }
  auto reports = map_project_clips(project, out);
  if (!reports) return reports.error();
  for (std::size_t c = 0; c < project.clips.size(); ++c) {
    const double built = project.clips[c].root_scale, now = (*reports)[c].root_scale;
    if (built > 0.0 && std::fabs(now - built) > 1e-6 * built) {
      std::ostringstream msg;
      msg.precision(7);
      msg << "maps onto the character skeleton with root scale " << now << " but the project (clip "
          << c << ") was built with " << built
          << "; the clip's or the character's skeleton changed since the build (build the "
             "project again)";
      return Error{project.clips[c].path, 0, msg.str()};
    }
  }
  return out;
}

Result<Skeleton> project_character_skeleton(const Project& project, const Motion& first_clip) {
  if (project.skeleton.empty()) return character_skeleton(first_clip);
  ImportOptions o;
  o.scale = project.skeleton_scale;
  return import_character_skeleton(project.skeleton, o);
}

Result<std::vector<MappingReport>> map_project_clips(const Project& project,
                                                     std::vector<Motion>& clips) {
  if (clips.empty()) return std::vector<MappingReport>{};
  auto character = project_character_skeleton(project, clips.front());
  if (!character) return character.error();
  if (Status s = check_joint_map_targets(project.joint_map, *character); !s) return s.error();
  std::vector<MappingReport> reports;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    auto mapped = map_onto_character(std::move(clips[c]), *character, project.joint_map);
    if (!mapped) {
      Error e = mapped.error();
      if (c < project.clips.size())
        e.file = project.clips[c].path;  // the clip as the user named it
      return e;
    }
    clips[c] = std::move(mapped->motion);
    reports.push_back(std::move(mapped->report));
  }
  return reports;
}

PoseFeatureOptions feature_options(const Project& project) {
  PoseFeatureOptions o;
  o.window = project.window;
  o.joint_weights = project.joint_weights;
  o.height = project.height;
  return o;
}

Result<PoseFeatures> build_project_features(const Project& project,
                                            const std::vector<Motion>& clips) {
  std::vector<const Motion*> ptrs;
  ptrs.reserve(clips.size());
  for (const Motion& m : clips) ptrs.push_back(&m);
  return PoseFeatures::build(ptrs, feature_options(project));
}

GraphBuildOptions graph_build_options(const Project& project) {
  GraphBuildOptions o;
  o.pose_threshold = project.pose_threshold;
  o.edge_threshold = project.edge_threshold;
  o.hubs = project.hubs;
  o.min_matches = project.min_matches;
  o.min_gap_s = project.min_gap_s;
  for (const Hub& h : project.graph.hubs)
    if (h.user_base) o.base_frames.push_back(h.base);
  return o;
}

int min_gap_frames(const Project& project) {
  const double s = project.min_gap_s > 0.0 ? project.min_gap_s : kDefaultMinGapSeconds;
  // Clamped in double first: an unvalidated project must not overflow lround.
  return static_cast<int>(std::lround(std::clamp(s * project.fps, 1.0, 1e9)));
}

std::string frame_ref_syntax_error(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size())
    return printable(text) + ": expected CLIP:FRAME (clip index or file stem, then a frame)";
  const std::string_view clip_text = text.substr(0, colon), frame_text = text.substr(colon + 1);
  int x = 0;
  if (is_digits(clip_text) && !parse_int(clip_text, x))
    return printable(text) + ": clip index " + printable(clip_text) + " out of range (too large)";
  const bool negative = !frame_text.empty() && frame_text[0] == '-';
  if (is_digits(frame_text.substr(negative ? 1 : 0)) && (negative || !parse_int(frame_text, x)))
    return printable(text) + ": frame " + printable(frame_text) +
           " out of range (frames count from 0 and fit an int)";
  if (!parse_int(frame_text, x)) return printable(text) + ": expected an integer frame after ':'";
  return {};
}

Result<int> parse_frame_ref(const Project& project, std::string_view text) {
  if (std::string e = frame_ref_syntax_error(text); !e.empty()) return Error{"", 0, e};
  const std::string quoted = printable(text);
  const auto colon = text.rfind(':');
  const std::string_view clip_text = text.substr(0, colon), frame_text = text.substr(colon + 1);
  const int clips = static_cast<int>(project.clips.size());
  // Every clip whose stem is clip_text: two make the stem ambiguous, and one
  // that is not the clip of that index makes a number ambiguous.
  std::vector<int> named;
  for (int c = 0; c < clips; ++c)
    if (clip_stem(project.clips[static_cast<std::size_t>(c)]) == clip_text) named.push_back(c);
  if (named.size() > 1)
    return Error{"", 0,
                 quoted + ": clips " + std::to_string(named[0]) + " and " +
                     std::to_string(named[1]) + " both have the stem " + printable(clip_text) +
                     (is_digits(clip_text) ? "; rename one of the files" : "; use the clip index")};
  int clip = -1;
  if (is_digits(clip_text)) {
    parse_int(clip_text, clip);
    if (!named.empty() && named[0] != clip)
      return Error{"", 0,
                   quoted + ": '" + std::string(clip_text) + "' is both clip index " +
                       std::string(clip_text) + " and the stem of clip " +
                       std::to_string(named[0]) + "; rename the file or give the other clip"};
    if (clip >= clips)
      return Error{"", 0,
                   quoted + ": clip index " + std::string(clip_text) + " out of range (" +
                       std::to_string(clips) + " clips)"};
  } else {
    if (named.empty()) {
      std::string stems;
      for (const ProjectClip& c : project.clips)
        stems += (stems.empty() ? "" : ", ") + clip_stem(c);
      return Error{"", 0,
                   quoted + ": no clip named " + printable(clip_text) + " (clips: " + stems + ")"};
    }
    clip = named[0];
  }
  int frame = 0;
  parse_int(frame_text, frame);
  const int frames = project.clips[static_cast<std::size_t>(clip)].frames;
  if (frame >= frames)
    return Error{"", 0,
                 quoted + ": frame " + std::to_string(frame) + " out of range for clip " +
                     std::to_string(clip) + " (" + std::to_string(frames) + " frames: 0.." +
                     std::to_string(frames - 1) + ")"};
  return clip_first_frames(project)[static_cast<std::size_t>(clip)] + frame;
}

std::string format_frame_ref(const Project& project, int frame) {
  const Frames fr{clip_first_frames(project)};
  const int c = fr.clip_of(frame);
  const std::string stem = clip_stem(project.clips[static_cast<std::size_t>(c)]);
  const bool unique =
      std::count_if(project.clips.begin(), project.clips.end(),
                    [&](const ProjectClip& o) { return clip_stem(o) == stem; }) == 1;
  const bool usable =
      unique && !stem.empty() && stem.find(':') == std::string::npos &&
      !std::all_of(stem.begin(), stem.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  return (usable ? stem : std::to_string(c)) + ":" +
         std::to_string(frame - fr.first[static_cast<std::size_t>(c)]);
}

}  // namespace fg
