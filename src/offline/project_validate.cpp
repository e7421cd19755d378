// The in-memory consistency checks of a project (validate_project): ranges of
// the settings, frames inside their clips, and a graph whose hubs, edges,
// fat edges and assignments agree with each other.
#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/offline/project.h"
#include "project_internal.h"
#include "utf8_text.h"

namespace fg {

namespace {

std::string describe(const Project& p, const ClipFrames& fr, int f) {
  if (f < 0 || f >= fr.total()) return "frame " + std::to_string(f);
  return format_frame_ref(p, f);
}

bool is_finite_positive(double x) { return std::isfinite(x) && x > 0.0; }
bool in_rate_range(double fps) { return fps > 0.0 && fps <= 10000.0; }

// Bounds of the metric: outside them distances overflow to infinity and NaN.
constexpr double kMaxJointWeight = 1e6;

Status check_frame(const ClipFrames& fr, int f, const std::string& where) {
  if (f < 0 || f >= fr.total())
    return invalid(where + ": frame " + std::to_string(f) +
                   " is outside the corpus (global frames 0.." + std::to_string(fr.total() - 1) +
                   ")");
  return Ok{};
}

Status check_sorted_unique(const std::vector<int>& v, const ClipFrames& fr,
                           const std::string& where) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (Status s = check_frame(fr, v[i], index_path(where, i)); !s) return s;
    if (i > 0 && v[i] <= v[i - 1])
      return invalid(index_path(where, i) + ": frames must be in increasing order without repeats");
  }
  return Ok{};
}

// [first, end); messages name the inclusive last frame, as the file does.
Status check_clip_range(const Project& p, const ClipFrames& fr, int clip, int first, int end,
                        const std::string& where) {
  const int last = end - 1;
  if (clip < 0 || clip >= fr.clips())
    return invalid(where + ": clip " + std::to_string(clip) + " out of range (" +
                   std::to_string(fr.clips()) + " clips)");
  const int lo = fr.first[static_cast<std::size_t>(clip)],
            hi = fr.first[static_cast<std::size_t>(clip) + 1];
  if (first < lo || first >= hi || last < lo || last >= hi)
    return invalid(where + ": frames " + std::to_string(first) + ".." + std::to_string(last) +
                   " are not inside clip " + std::to_string(clip) + " (" +
                   clip_name(p.clips[static_cast<std::size_t>(clip)]) + ", global frames " +
                   std::to_string(lo) + ".." + std::to_string(hi - 1) + ")");
  if (first >= last) return invalid(where + ": first frame must come before last frame");
  return Ok{};
}

Status check_text(const std::string& text, const std::string& where) {
  if (!valid_utf8(text))
    return invalid(where + ": " + printable(text) +
                   " is not valid UTF-8 (a project is JSON text; rename it with UTF-8 characters)");
  return Ok{};
}

// Clip paths, frame counts and import settings.
Status check_clips(const Project& p) {
  if (p.clips.empty()) return invalid("clips: a project needs at least one clip");
  long long total = 0;
  for (std::size_t c = 0; c < p.clips.size(); ++c) {
    const ProjectClip& clip = p.clips[c];
    const std::string where = index_path("clips", c);
    if (clip.path.empty()) return invalid(where + ".path: empty");
    if (Status s = check_text(clip.path, where + ".path"); !s) return s;
    if (Status s = check_text(clip.asf, where + ".asf"); !s) return s;
    if (clip.frames <= 0) return invalid(where + ".frames: expected a positive frame count");
    total += clip.frames;
    if (total > kMaxProjectFrames)
      return invalid(where + ".frames: the clips hold more than " +
                     std::to_string(kMaxProjectFrames) + " frames in all");
    if (clip.scale && !(*clip.scale >= kMinImportScale && *clip.scale <= kMaxImportScale))
      return invalid(where + ".scale: expected metres per file unit between 1e-6 and 1e6");
    if (clip.source_fps && !in_rate_range(*clip.source_fps))
      return invalid(where + ".source_fps: expected a frame rate in (0, 10000]");
    if (!(clip.root_scale == 0.0 ||
          (clip.root_scale >= kMinRootScale && clip.root_scale <= kMaxRootScale)))
      return invalid(where + ".root_scale: expected a scale between 0.001 and 1000");
  }
  return Ok{};
}

// The character skeleton and joint map.
Status check_character(const Project& p) {
  if (Status s = check_text(p.skeleton, "character.skeleton"); !s) return s;
  if (p.skeleton_scale &&
      !(*p.skeleton_scale >= kMinImportScale && *p.skeleton_scale <= kMaxImportScale))
    return invalid("character.scale: expected metres per file unit between 1e-6 and 1e6");
  if (p.skeleton_scale && p.skeleton.empty())
    return invalid("character.scale: given without character.skeleton");
  for (std::size_t e = 0; e < p.joint_map.entries.size(); ++e) {
    const std::string where = index_path("character.joint_map", e);
    if (Status s = check_text(p.joint_map.entries[e].clip_name, where + "[0]"); !s) return s;
    if (Status s = check_text(p.joint_map.entries[e].character_name, where + "[1]"); !s) return s;
  }
  if (Status m = validate_joint_map(p.joint_map); !m)
    return invalid("character.joint_map: " + m.error().message);
  return Ok{};
}

// The metric and build settings, fat edge names and the parameterization.
Status check_settings(const Project& p, const Status& parameterization_read) {
  if (!in_rate_range(p.fps)) return invalid("metric.fps: expected a frame rate in (0, 10000]");
  if (p.window && (*p.window < 1 || *p.window > kMaxWindowFrames))
    return invalid("metric.window: expected a frame count from 1 to " +
                   std::to_string(kMaxWindowFrames) + " (or no entry: a third of a second)");
  for (std::size_t j = 0; j < p.joint_weights.size(); ++j)
    if (!(p.joint_weights[j] >= 0.0 && p.joint_weights[j] <= kMaxJointWeight))
      return invalid(index_path("metric.joint_weights", j) +
                     ": expected a weight between 0 and 1e6");
  if (p.height && !(*p.height >= kMinCharacterHeight && *p.height <= kMaxCharacterHeight))
    return invalid(
        "metric.height: expected a height between 0.001 and 1000 metres (or no entry: "
        "measured)");
  if (!is_finite_positive(p.pose_threshold))
    return invalid("build.pose_threshold: expected a positive threshold");
  if (!is_finite_positive(p.edge_threshold))
    return invalid("build.edge_threshold: expected a positive threshold");
  if (p.hubs < 0 || p.hubs > kMaxAutomaticHubs)
    return invalid("build.hubs: expected 0 (automatic) or a count up to " +
                   std::to_string(kMaxAutomaticHubs));
  if (p.min_matches && (*p.min_matches < kMinMatchesLeast || *p.min_matches > kMaxMinMatches))
    return invalid("build.min_matches: expected a count from " + std::to_string(kMinMatchesLeast) +
                   " to " + std::to_string(kMaxMinMatches) + " (or no entry: the default)");
  if (!(p.min_gap_s >= 0.0 && p.min_gap_s <= kMaxMinGapSeconds))
    return invalid("build.min_gap_s: expected a duration between 0 and " +
                   std::to_string(static_cast<int>(kMaxMinGapSeconds)) + " seconds");
  if (p.mirror_hubs && mirror_clips(p).empty())
    return invalid(
        "build.mirror_hubs: expected mirrored clips (\"mirrored\": true) beside "
        "their files");
  for (std::size_t f = 0; f < p.graph.fat_edges.size(); ++f)
    if (Status s = check_text(p.graph.fat_edges[f].name, index_path("fat_edges", f) + ".name"); !s)
      return s;
  if (!parameterization_read) return parameterization_read;
  return validate_parameter_settings(p.parameterization,
                                     static_cast<int>(p.graph.fat_edges.size()));
}

// Hub frames and matches: sorted, inside the corpus, holding the base and
// the added frames and none of the removed ones; one hub per base.
Status check_hubs(const Project& p, const ClipFrames& fr) {
  const FatGraph& g = p.graph;
  for (std::size_t h = 0; h < g.hubs.size(); ++h) {
    const Hub& hub = g.hubs[h];
    const std::string where = index_path("hubs", h);
    if (Status s = check_frame(fr, hub.base, where + ".base"); !s) return s;
    if (Status s = check_sorted_unique(hub.matches, fr, where + ".matches"); !s) return s;
    if (Status s = check_sorted_unique(hub.added, fr, where + ".added"); !s) return s;
    if (Status s = check_sorted_unique(hub.removed, fr, where + ".removed"); !s) return s;
    auto in_matches = [&](int f) {
      return std::binary_search(hub.matches.begin(), hub.matches.end(), f);
    };
    if (!in_matches(hub.base))
      return invalid(where + ".matches: must hold the base frame " + describe(p, fr, hub.base));
    for (std::size_t i = 0; i < hub.added.size(); ++i)
      if (!in_matches(hub.added[i]))
        return invalid(index_path(where + ".added", i) + ": " + describe(p, fr, hub.added[i]) +
                       " was added by hand but is not among the matches");
    for (std::size_t i = 0; i < hub.removed.size(); ++i)
      if (in_matches(hub.removed[i]))
        return invalid(index_path(where + ".removed", i) + ": " + describe(p, fr, hub.removed[i]) +
                       " was removed by hand but is still among the matches");
    for (std::size_t o = 0; o < h; ++o)
      if (g.hubs[o].base == hub.base)
        return invalid(where + ".base: " + describe(p, fr, hub.base) +
                       " is also the base of hubs[" + std::to_string(o) + "]");
  }
  return Ok{};
}

// Edges: inside one clip, first before last, ends among their hubs' matches.
Status check_edges(const Project& p, const ClipFrames& fr) {
  const FatGraph& g = p.graph;
  const int hub_count = static_cast<int>(g.hubs.size());
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& edge = g.edges[e];
    const std::string where = index_path("edges", e);
    if (Status s = check_clip_range(p, fr, edge.clip, edge.first, edge.end, where); !s) return s;
    for (const auto& [hub, frame, name] :
         {std::tuple{edge.from, edge.first, "from"}, std::tuple{edge.to, edge.end - 1, "to"}}) {
      if (hub < 0 || hub >= hub_count)
        return invalid(join_path(where, name) + ": hub " + std::to_string(hub) + " out of range (" +
                       std::to_string(hub_count) + " hubs)");
      const auto& m = g.hubs[static_cast<std::size_t>(hub)].matches;
      if (!std::binary_search(m.begin(), m.end(), frame))
        return invalid(where + ": " + (std::string(name) == "from" ? "first" : "last") + " frame " +
                       describe(p, fr, frame) + " is not a match of hub " + std::to_string(hub));
    }
  }
  return Ok{};
}

// Fat edges: hubs in range, members joining those hubs, no edge in two.
Status check_fat_edges(const FatGraph& g) {
  const int hub_count = static_cast<int>(g.hubs.size());
  std::vector<int> owner(g.edges.size(), -1);
  for (std::size_t f = 0; f < g.fat_edges.size(); ++f) {
    const FatEdge& fat = g.fat_edges[f];
    const std::string where = index_path("fat_edges", f);
    for (const auto& [hub, name] : {std::pair{fat.from, "from"}, std::pair{fat.to, "to"}})
      if (hub < 0 || hub >= hub_count)
        return invalid(join_path(where, name) + ": hub " + std::to_string(hub) + " out of range (" +
                       std::to_string(hub_count) + " hubs)");
    if (fat.members.empty()) return invalid(where + ".members: a fat edge needs at least one edge");
    for (std::size_t i = 0; i < fat.members.size(); ++i) {
      const int e = fat.members[i];
      const std::string mw = index_path(where + ".members", i);
      if (e < 0 || e >= static_cast<int>(g.edges.size()))
        return invalid(mw + ": edge " + std::to_string(e) + " out of range (" +
                       std::to_string(g.edges.size()) + " edges)");
      const Edge& edge = g.edges[static_cast<std::size_t>(e)];
      if (edge.from != fat.from || edge.to != fat.to)
        return invalid(mw + ": edge " + std::to_string(e) + " joins hubs " +
                       std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                       " but the fat edge joins " + std::to_string(fat.from) + " -> " +
                       std::to_string(fat.to));
      int& o = owner[static_cast<std::size_t>(e)];
      if (o == static_cast<int>(f))
        return invalid(mw + ": edge " + std::to_string(e) + " is listed twice");
      if (o >= 0)
        return invalid(mw + ": edge " + std::to_string(e) + " is already a member of fat_edges[" +
                       std::to_string(o) + "]");
      o = static_cast<int>(f);
    }
  }
  return Ok{};
}

Status check_assignments(const Project& p, const ClipFrames& fr) {
  for (std::size_t a = 0; a < p.graph.assignments.size(); ++a) {
    const EdgeAssignment& as = p.graph.assignments[a];
    const std::string where = index_path("assignments", a);
    if (Status s = check_clip_range(p, fr, as.clip, as.first, as.end, where + ".edge"); !s)
      return s;
    if (!as.alone)
      if (Status s =
              check_clip_range(p, fr, as.with_clip, as.with_first, as.with_end, where + ".with");
          !s)
        return s;
  }
  return Ok{};
}

}  // namespace

Status check_project(const Project& p, const Status& parameterization_read) {
  if (Status s = check_clips(p); !s) return s;
  if (Status s = check_character(p); !s) return s;
  if (Status s = check_settings(p, parameterization_read); !s) return s;
  const ClipFrames fr{clip_first_frames(p)};
  if (Status s = check_hubs(p, fr); !s) return s;
  if (Status s = check_edges(p, fr); !s) return s;
  if (Status s = check_fat_edges(p.graph); !s) return s;
  return check_assignments(p, fr);
}

Status validate_project(const Project& project, const std::string& file) {
  if (Status s = check_project(project); !s) {
    Error e = s.error();
    e.file = file;
    return e;
  }
  return Ok{};
}

}  // namespace fg
