#include "fatgraph/offline/parameter_settings.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/runtime/parameter_space.h"
#include "parameter_settings_json.h"

namespace fg {

namespace {

using json = nlohmann::json;

Error bad(std::string message) { return Error{"", 0, std::move(message)}; }

// The ranges, shared by the file's reader and validate_parameter_settings so
// that both say the same thing about the same value.
constexpr long long kMinSamples = kMinParameterSamples, kMaxSamples = kMaxParameterSamples;
constexpr long long kMaxSeed = std::numeric_limits<long long>::max();
constexpr double kMaxTime = 1e7;

bool valid_time(double t) { return std::isfinite(t) && t >= 0.0 && t <= kMaxTime; }
bool valid_bound(double b) { return b > 0.0 && b <= kMaxExtrapolationBound; }

Status in_range(long long v, const std::string& where, long long lo, long long hi) {
  if (v < lo || v > hi)
    return bad(where + ": expected " + std::to_string(lo) + " to " + std::to_string(hi));
  return Ok{};
}

// `where` names the entry; `seen` marks the fat edges already listed.
Status check_fat_edge(long long v, const std::string& where, std::vector<char>& seen) {
  if (Status k = in_range(v, where + ".fat_edge", 0, static_cast<long long>(seen.size()) - 1); !k)
    return k;
  if (seen[static_cast<std::size_t>(v)]++)
    return bad(where + ".fat_edge: fat edge " + std::to_string(v) + " is listed twice");
  return Ok{};
}

const char* const kTimeExpected = ".time: expected a reference frame (a number >= 0)";
const char* const kBoundExpected = ".extrapolation_bound: expected a number in (0, 1]";

Status only_keys(const json& j, const std::string& where, std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) return bad(where + ": unknown key \"" + it.key() + "\"");
  }
  return Ok{};
}

Status whole(const json& j, const std::string& where, long long lo, long long hi, long long& out) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    return bad(where + ": expected a whole number");
  if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
    return bad(where + ": expected " + std::to_string(lo) + " to " + std::to_string(hi));
  const long long v = j.get<long long>();
  if (Status k = in_range(v, where, lo, hi); !k) return k;
  out = v;
  return Ok{};
}

// One entry of "edges"; `seen` marks the fat edges already listed.
Status parse_edge(const json& e, const std::string& where, int fat_edges, std::vector<char>& seen,
                  EdgeParameterSettings& s) {
  if (!e.is_object()) return bad(where + ": expected an object");
  if (Status k = only_keys(e, where,
                           {"fat_edge", "enabled", "joint", "time", "samples", "grid", "seed",
                            "extrapolate", "extrapolation_bound"});
      !k)
    return k;
  if (!e.contains("fat_edge")) return bad(where + ".fat_edge: missing");
  if (fat_edges == 0) return bad(where + ".fat_edge: the project has no fat edge");
  long long v = 0;
  if (Status k = whole(e["fat_edge"], where + ".fat_edge", 0, fat_edges - 1, v); !k) return k;
  if (Status k = check_fat_edge(v, where, seen); !k) return k;
  s.fat_edge = static_cast<int>(v);
  if (e.contains("enabled")) {
    if (!e["enabled"].is_boolean()) return bad(where + ".enabled: expected true or false");
    s.enabled = e["enabled"].get<bool>();
  }
  if (e.contains("joint")) {
    if (!e["joint"].is_string()) return bad(where + ".joint: expected a joint's name");
    s.joint = e["joint"].get<std::string>();
  }
  if (e.contains("time")) {
    if (!e["time"].is_number() || !valid_time(e["time"].get<double>()))
      return bad(where + kTimeExpected);
    s.time = e["time"].get<double>();
  }
  if (e.contains("extrapolate")) {
    if (!e["extrapolate"].is_boolean()) return bad(where + ".extrapolate: expected true or false");
    s.extrapolate = e["extrapolate"].get<bool>();
  }
  if (e.contains("extrapolation_bound")) {
    const json& b = e["extrapolation_bound"];
    if (!b.is_number() || !valid_bound(b.get<double>())) return bad(where + kBoundExpected);
    s.extrapolation_bound = b.get<double>();
  }
  if (e.contains("samples")) {
    if (Status k = whole(e["samples"], where + ".samples", kMinSamples, kMaxSamples, v); !k)
      return k;
    s.samples = static_cast<int>(v);
  }
  if (e.contains("grid")) {
    if (Status k = whole(e["grid"], where + ".grid", rt::kMinGrid, rt::kMaxGrid, v); !k) return k;
    s.grid = static_cast<int>(v);
  }
  if (e.contains("seed")) {
    if (Status k = whole(e["seed"], where + ".seed", 0, kMaxSeed, v); !k) return k;
    s.seed = static_cast<std::uint64_t>(v);
  }
  return Ok{};
}

Status parse(const json& j, int fat_edges, ParameterSettings& out) {
  const std::string root = "parameterization";
  if (!j.is_object()) return bad(root + ": expected an object");
  if (Status k = only_keys(j, root, {"automatic", "edges"}); !k) return k;
  if (j.contains("automatic")) {
    if (!j["automatic"].is_boolean()) return bad(root + ".automatic: expected true or false");
    out.automatic = j["automatic"].get<bool>();
  }
  if (j.contains("edges")) {
    const json& edges = j["edges"];
    if (!edges.is_array()) return bad(root + ".edges: expected an array");
    std::vector<char> seen(static_cast<std::size_t>(fat_edges), 0);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      EdgeParameterSettings s;
      if (Status k =
              parse_edge(edges[i], root + ".edges[" + std::to_string(i) + "]", fat_edges, seen, s);
          !k)
        return k;
      out.edges.push_back(std::move(s));
    }
  }
  return Ok{};
}

}  // namespace

Status parse_parameter_settings(const nlohmann::json& settings_json, int fat_edges,
                                ParameterSettings& out) {
  out = {};
  return parse(settings_json, fat_edges, out);
}

// The reader's checks in the reader's order, on values already typed.
Status validate_parameter_settings(const ParameterSettings& settings, int fat_edges) {
  std::vector<char> seen(static_cast<std::size_t>(std::max(fat_edges, 0)), 0);
  for (std::size_t i = 0; i < settings.edges.size(); ++i) {
    const EdgeParameterSettings& s = settings.edges[i];
    const std::string where = "parameterization.edges[" + std::to_string(i) + "]";
    if (fat_edges <= 0) return bad(where + ".fat_edge: the project has no fat edge");
    if (Status k = check_fat_edge(s.fat_edge, where, seen); !k) return k;
    // A negative time (NaN too: neither is written) means automatic.
    if (s.time >= 0.0 && !valid_time(s.time)) return bad(where + kTimeExpected);
    if (!valid_bound(s.extrapolation_bound)) return bad(where + kBoundExpected);
    if (Status k = in_range(s.samples, where + ".samples", kMinSamples, kMaxSamples); !k) return k;
    if (Status k = in_range(s.grid, where + ".grid", rt::kMinGrid, rt::kMaxGrid); !k) return k;
    if (s.seed > static_cast<std::uint64_t>(kMaxSeed))
      return bad(where + ".seed: expected 0 to " + std::to_string(kMaxSeed));
  }
  return Ok{};
}

nlohmann::json parameter_settings_json(const ParameterSettings& settings) {
  nlohmann::json j = nlohmann::json::object();
  j["automatic"] = settings.automatic;
  nlohmann::json edges = nlohmann::json::array();
  for (const EdgeParameterSettings& s : settings.edges) {
    nlohmann::json e = nlohmann::json::object();
    e["fat_edge"] = s.fat_edge;
    e["enabled"] = s.enabled;
    if (!s.joint.empty()) e["joint"] = s.joint;
    if (s.time >= 0.0) e["time"] = s.time;
    e["samples"] = s.samples;
    e["grid"] = s.grid;
    e["seed"] = s.seed;
    e["extrapolate"] = s.extrapolate;
    e["extrapolation_bound"] = s.extrapolation_bound;
    edges.push_back(std::move(e));
  }
  j["edges"] = std::move(edges);
  return j;
}

const EdgeParameterSettings* find_edge_settings(const ParameterSettings& settings, int k) {
  for (const EdgeParameterSettings& s : settings.edges)
    if (s.fat_edge == k) return &s;
  return nullptr;
}

}  // namespace fg
