// Writing a project file (save_project): the project as JSON in the order
// docs/project_file.md gives, printed compactly enough to read and diff.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/offline/project.h"
#include "parameter_settings_json.h"
#include "project_internal.h"

namespace fg {

namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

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

ordered_json frame_json(const ClipFrames& fr, int f) {
  const int c = fr.clip_of(f);
  return ordered_json{{"clip", c}, {"frame", f - fr.first[static_cast<std::size_t>(c)]}};
}

ordered_json frames_json(const ClipFrames& fr, const std::vector<int>& v) {
  ordered_json a = ordered_json::array();
  for (int f : v) a.push_back(frame_json(fr, f));
  return a;
}

// [first, end) as the file stores it: "last" is the inclusive last frame.
ordered_json range_json(const ClipFrames& fr, int clip, int first, int end) {
  const int base = fr.first[static_cast<std::size_t>(clip)];
  return ordered_json{{"clip", clip}, {"first", first - base}, {"last", end - 1 - base}};
}

ordered_json to_json(const Project& p, const fs::path& folder) {
  const ClipFrames fr{clip_first_frames(p)};
  ordered_json j;
  j["format"] = kProjectFormat;
  j["version"] = kProjectVersion;
  ordered_json clips = ordered_json::array();
  for (const ProjectClip& c : p.clips) {
    ordered_json cj{{"path", file_path(c.path, c.path_absolute, folder)}};
    if (!c.take.empty()) cj["take"] = c.take;
    cj["frames"] = c.frames;
    if (c.scale) cj["scale"] = *c.scale;
    if (c.source_fps) cj["source_fps"] = *c.source_fps;
    if (!c.asf.empty()) cj["asf"] = file_path(c.asf, c.asf_absolute, folder);
    if (c.root_scale > 0.0) cj["root_scale"] = c.root_scale;
    if (c.mirrored) cj["mirrored"] = true;
    clips.push_back(std::move(cj));
  }
  if (!p.skeleton.empty() || !p.joint_map.empty() || !p.rest_poses.empty()) {
    ordered_json character = ordered_json::object();
    if (!p.skeleton.empty())
      character["skeleton"] = file_path(p.skeleton, p.skeleton_absolute, folder);
    if (p.skeleton_scale) character["scale"] = *p.skeleton_scale;
    ordered_json map = ordered_json::array();
    for (const JointMapEntry& e : p.joint_map.entries)
      map.push_back(ordered_json::array({e.clip_name, e.character_name}));
    if (!map.empty()) character["joint_map"] = std::move(map);
    ordered_json poses = ordered_json::array();
    for (const RestPoseRef& r : p.rest_poses) {
      ordered_json pose{{"path", file_path(r.path, r.path_absolute, folder)}};
      if (!r.take.empty()) pose["take"] = r.take;
      pose["frame"] = r.frame;
      poses.push_back(std::move(pose));
    }
    if (!poses.empty()) character["rest_poses"] = std::move(poses);
    j["character"] = std::move(character);
  }
  j["clips"] = std::move(clips);
  j["metric"] = {{"fps", p.fps}};
  if (p.window) j["metric"]["window"] = *p.window;
  j["metric"]["joint_weights"] = p.joint_weights;
  if (p.height) j["metric"]["height"] = *p.height;
  j["build"] = {
      {"pose_threshold", p.pose_threshold}, {"edge_threshold", p.edge_threshold}, {"hubs", p.hubs}};
  if (p.min_matches) j["build"]["min_matches"] = *p.min_matches;
  j["build"]["min_gap_s"] = p.min_gap_s;
  if (p.mirror_hubs) j["build"]["mirror_hubs"] = true;
  if (p.match_contacts) j["build"]["match_contacts"] = true;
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
    ordered_json ej = range_json(fr, e.clip, e.first, e.end);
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
    ordered_json aj{{"edge", range_json(fr, a.clip, a.first, a.end)}, {"alone", a.alone}};
    if (!a.alone) aj["with"] = range_json(fr, a.with_clip, a.with_first, a.with_end);
    assignments.push_back(std::move(aj));
  }
  j["assignments"] = std::move(assignments);
  // The default settings stay {}, as a new project has always written them;
  // otherwise keys in parameter_settings_json's (sorted) order.
  const ParameterSettings& settings = p.parameterization;
  j["parameterization"] = settings.automatic && settings.edges.empty()
                              ? ordered_json::object()
                              : ordered_json::parse(parameter_settings_json(settings).dump());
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

}  // namespace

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
      [&](std::ostream& out) -> Status {
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        return Ok{};
      },
      unchanged_since);
}

}  // namespace fg
