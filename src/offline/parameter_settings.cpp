#include "fatgraph/offline/parameter_settings.h"

#include <cmath>

#include "fatgraph/runtime/parameter_space.h"

namespace fg {

namespace {

struct Bad {
  std::string message;
};

void only_keys(const nlohmann::json& j, const std::string& where,
               std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) throw Bad{where + ": unknown key \"" + it.key() + "\""};
  }
}

long long whole(const nlohmann::json& j, const std::string& where, long long lo, long long hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    throw Bad{where + ": expected a whole number"};
  if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
    throw Bad{where + ": expected " + std::to_string(lo) + " to " + std::to_string(hi)};
  const long long v = j.get<long long>();
  if (v < lo || v > hi)
    throw Bad{where + ": expected " + std::to_string(lo) + " to " + std::to_string(hi)};
  return v;
}

}  // namespace

std::string parse_parameter_settings(const nlohmann::json& json, int fat_edges,
                                     ParameterSettings& out) {
  out = {};
  try {
    const std::string root = "parameterization";
    if (!json.is_object()) throw Bad{root + ": expected an object"};
    only_keys(json, root, {"automatic", "edges"});
    if (json.contains("automatic")) {
      if (!json["automatic"].is_boolean()) throw Bad{root + ".automatic: expected true or false"};
      out.automatic = json["automatic"].get<bool>();
    }
    if (json.contains("edges")) {
      const nlohmann::json& edges = json["edges"];
      if (!edges.is_array()) throw Bad{root + ".edges: expected an array"};
      std::vector<char> seen(static_cast<std::size_t>(fat_edges), 0);
      for (std::size_t i = 0; i < edges.size(); ++i) {
        const std::string where = root + ".edges[" + std::to_string(i) + "]";
        const nlohmann::json& e = edges[i];
        if (!e.is_object()) throw Bad{where + ": expected an object"};
        only_keys(e, where,
                  {"fat_edge", "enabled", "joint", "time", "samples", "grid", "seed", "extrapolate",
                   "extrapolation_bound"});
        if (!e.contains("fat_edge")) throw Bad{where + ".fat_edge: missing"};
        if (fat_edges == 0) throw Bad{where + ".fat_edge: the project has no fat edge"};
        EdgeParameterSettings s;
        s.fat_edge = static_cast<int>(whole(e["fat_edge"], where + ".fat_edge", 0, fat_edges - 1));
        if (seen[static_cast<std::size_t>(s.fat_edge)]++)
          throw Bad{where + ".fat_edge: fat edge " + std::to_string(s.fat_edge) +
                    " is listed twice"};
        if (e.contains("enabled")) {
          if (!e["enabled"].is_boolean()) throw Bad{where + ".enabled: expected true or false"};
          s.enabled = e["enabled"].get<bool>();
        }
        if (e.contains("joint")) {
          if (!e["joint"].is_string()) throw Bad{where + ".joint: expected a joint's name"};
          s.joint = e["joint"].get<std::string>();
        }
        if (e.contains("time")) {
          if (!e["time"].is_number() || !std::isfinite(e["time"].get<double>()) ||
              e["time"].get<double>() < 0.0 || e["time"].get<double>() > 1e7)
            throw Bad{where + ".time: expected a reference frame (a number >= 0)"};
          s.time = e["time"].get<double>();
        }
        if (e.contains("extrapolate")) {
          if (!e["extrapolate"].is_boolean())
            throw Bad{where + ".extrapolate: expected true or false"};
          s.extrapolate = e["extrapolate"].get<bool>();
        }
        if (e.contains("extrapolation_bound")) {
          const nlohmann::json& b = e["extrapolation_bound"];
          if (!b.is_number() || !(b.get<double>() > 0.0 && b.get<double>() <= 1.0))
            throw Bad{where + ".extrapolation_bound: expected a number in (0, 1]"};
          s.extrapolation_bound = b.get<double>();
        }
        if (e.contains("samples"))
          s.samples = static_cast<int>(whole(e["samples"], where + ".samples", 3, 100000));
        if (e.contains("grid"))
          s.grid = static_cast<int>(whole(e["grid"], where + ".grid", rt::kMinGrid, rt::kMaxGrid));
        if (e.contains("seed"))
          s.seed = static_cast<std::uint64_t>(
              whole(e["seed"], where + ".seed", 0, std::numeric_limits<long long>::max()));
        out.edges.push_back(std::move(s));
      }
    }
  } catch (const Bad& b) {
    return b.message;
  }
  return {};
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
