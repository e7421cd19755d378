#include "fatgraph/offline/project_edit.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "fatgraph/offline/graph_builder.h"

namespace fg {

namespace {

bool contains(const std::vector<int>& v, int x) {
  return std::binary_search(v.begin(), v.end(), x);
}
void insert_sorted(std::vector<int>& v, int x) {
  const auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it == v.end() || *it != x) v.insert(it, x);
}
void erase_value(std::vector<int>& v, int x) { std::erase(v, x); }

Error edit_error(std::string message) {
  return Error{"", 0, std::move(message), ErrorCode::kInvalidArgument};
}

int total_frames(const Project& p) { return clip_first_frames(p).back(); }

Status check_index(int index, std::size_t count, const char* what, const char* plural) {
  if (index >= 0 && static_cast<std::size_t>(index) < count) return Ok{};
  return edit_error(std::string(what) + " " + std::to_string(index) + " out of range (" +
                    std::to_string(count) + " " + plural + ")");
}

Status check_frame(const Project& p, int frame) {
  const int total = total_frames(p);
  if (frame >= 0 && frame < total) return Ok{};
  return edit_error("frame " + std::to_string(frame) + " is outside the corpus (" +
                    std::to_string(total) + " frames: 0.." + std::to_string(total - 1) + ")");
}

std::string hub_name(int hub) { return "hub " + std::to_string(hub); }

Status check_can_add(const Project& p, int hub, int frame) {
  if (auto st = check_frame(p, frame); !st) return st;
  if (!contains(p.graph.hubs[static_cast<std::size_t>(hub)].matches, frame)) return Ok{};
  return edit_error(format_frame_ref(p, frame) + " is already a match of " + hub_name(hub));
}

Status check_can_remove(const Project& p, int hub, int frame) {
  if (auto st = check_frame(p, frame); !st) return st;
  const Hub& h = p.graph.hubs[static_cast<std::size_t>(hub)];
  if (frame == h.base)
    return edit_error(format_frame_ref(p, frame) + " is the base of " + hub_name(hub) +
                      "; move the base instead");
  if (contains(h.matches, frame)) return Ok{};
  return edit_error(format_frame_ref(p, frame) + " is not a match of " + hub_name(hub));
}

// Hand edits of a match set, recorded so that a rebuild with the same base
// keeps them.
void add_by_hand(Hub& h, int frame) {
  if (contains(h.removed, frame))
    erase_value(h.removed, frame);  // an automatic match the user had removed
  else
    insert_sorted(h.added, frame);
  insert_sorted(h.matches, frame);
}
void remove_by_hand(Hub& h, int frame) {
  erase_value(h.matches, frame);
  if (contains(h.added, frame))
    erase_value(h.added, frame);
  else
    insert_sorted(h.removed, frame);
}

std::vector<std::string> lost_names(const FatGraph& before, const FatGraph& after) {
  std::set<std::string> kept;
  for (const FatEdge& f : after.fat_edges)
    if (!f.name.empty()) kept.insert(f.name);
  std::vector<std::string> lost;
  for (const FatEdge& f : before.fat_edges)
    if (!f.name.empty() && !kept.count(f.name)) lost.push_back(f.name);
  return lost;
}

// Rebuilds the edges of `graph` (an edited copy of the project's graph) and
// commits it to the project only when that succeeds.
Result<EditOutcome> commit_rebuild(Project& project, const PoseFeatures& features, FatGraph graph,
                                   const EditProgress& progress) {
  if (auto st = rebuild_edges(features, graph, project.edge_threshold, progress); !st)
    return st.error();
  EditOutcome outcome{lost_names(project.graph, graph)};
  project.graph = std::move(graph);
  return outcome;
}

// The match set of a new user base, refused when another hub has that base.
Result<std::vector<int>> user_base_matches(const Project& p, const PoseFeatures& features,
                                           int frame, int except_hub) {
  if (auto st = check_frame(p, frame); !st) return st.error();
  for (std::size_t h = 0; h < p.graph.hubs.size(); ++h)
    if (static_cast<int>(h) != except_hub && p.graph.hubs[h].base == frame)
      return edit_error(format_frame_ref(p, frame) + " is already the base of " +
                        hub_name(static_cast<int>(h)));
  return find_match_set(features, frame, p.pose_threshold, min_gap_frames(p), p.match_contacts);
}

Result<EditOutcome> assign_edge(Project& project, const PoseFeatures& features,
                                EdgeAssignment assignment, const EditProgress& progress) {
  FatGraph graph = project.graph;
  // The newest decision about an edge replaces older ones.
  std::erase_if(graph.assignments, [&](const EdgeAssignment& o) {
    return o.clip == assignment.clip && o.first == assignment.first && o.end == assignment.end;
  });
  graph.assignments.push_back(assignment);
  return commit_rebuild(project, features, std::move(graph), progress);
}

EdgeAssignment assignment_for(const Edge& edge) {
  EdgeAssignment a;
  a.clip = edge.clip;
  a.first = edge.first;
  a.end = edge.end;
  return a;
}

}  // namespace

Status rename_fat_edge(Project& project, int fat_edge, std::string_view name) {
  std::vector<FatEdge>& fats = project.graph.fat_edges;
  if (auto st = check_index(fat_edge, fats.size(), "fat edge", "fat edges"); !st) return st;
  for (std::size_t f = 0; f < fats.size(); ++f)
    if (static_cast<int>(f) != fat_edge && !name.empty() && fats[f].name == name)
      return edit_error("'" + std::string(name) + "' is already the name of fat edge " +
                        std::to_string(f));
  fats[static_cast<std::size_t>(fat_edge)].name = std::string(name);
  return Ok{};
}

Result<EditOutcome> add_match(Project& project, const PoseFeatures& features, int hub, int frame,
                              const EditProgress& progress) {
  if (auto st = check_index(hub, project.graph.hubs.size(), "hub", "hubs"); !st) return st.error();
  if (auto st = check_can_add(project, hub, frame); !st) return st.error();
  FatGraph graph = project.graph;
  add_by_hand(graph.hubs[static_cast<std::size_t>(hub)], frame);
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> remove_match(Project& project, const PoseFeatures& features, int hub, int frame,
                                 const EditProgress& progress) {
  if (auto st = check_index(hub, project.graph.hubs.size(), "hub", "hubs"); !st) return st.error();
  if (auto st = check_can_remove(project, hub, frame); !st) return st.error();
  FatGraph graph = project.graph;
  remove_by_hand(graph.hubs[static_cast<std::size_t>(hub)], frame);
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> move_match(Project& project, const PoseFeatures& features, int hub, int from,
                               int to, const EditProgress& progress) {
  if (auto st = check_index(hub, project.graph.hubs.size(), "hub", "hubs"); !st) return st.error();
  if (auto st = check_can_remove(project, hub, from); !st) return st.error();
  if (auto st = check_can_add(project, hub, to); !st) return st.error();
  FatGraph graph = project.graph;
  Hub& h = graph.hubs[static_cast<std::size_t>(hub)];
  remove_by_hand(h, from);
  add_by_hand(h, to);
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> set_base(Project& project, const PoseFeatures& features, int hub, int frame,
                             const EditProgress& progress) {
  if (auto st = check_index(hub, project.graph.hubs.size(), "hub", "hubs"); !st) return st.error();
  auto matches = user_base_matches(project, features, frame, hub);
  if (!matches) return matches.error();
  FatGraph graph = project.graph;
  Hub fresh;
  fresh.base = frame;
  fresh.matches = std::move(*matches);
  fresh.user_base = true;
  graph.hubs[static_cast<std::size_t>(hub)] = std::move(fresh);
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> add_hub(Project& project, const PoseFeatures& features, int frame,
                            const EditProgress& progress) {
  auto matches = user_base_matches(project, features, frame, -1);
  if (!matches) return matches.error();
  FatGraph graph = project.graph;
  Hub fresh;
  fresh.base = frame;
  fresh.matches = std::move(*matches);
  fresh.user_base = true;
  graph.hubs.push_back(std::move(fresh));
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> remove_hub(Project& project, const PoseFeatures& features, int hub,
                               const EditProgress& progress) {
  if (auto st = check_index(hub, project.graph.hubs.size(), "hub", "hubs"); !st) return st.error();
  FatGraph graph = project.graph;
  graph.hubs.erase(graph.hubs.begin() + hub);
  return commit_rebuild(project, features, std::move(graph), progress);
}

Result<EditOutcome> move_edge(Project& project, const PoseFeatures& features, int edge,
                              int to_fat_edge, const EditProgress& progress) {
  const FatGraph& g = project.graph;
  if (auto st = check_index(edge, g.edges.size(), "edge", "edges"); !st) return st.error();
  if (auto st = check_index(to_fat_edge, g.fat_edges.size(), "fat edge", "fat edges"); !st)
    return st.error();
  const Edge& e = g.edges[static_cast<std::size_t>(edge)];
  const FatEdge& target = g.fat_edges[static_cast<std::size_t>(to_fat_edge)];
  if (fat_edge_of(g, edge) == to_fat_edge)
    return edit_error("edge " + std::to_string(edge) + " is already in fat edge " +
                      std::to_string(to_fat_edge));
  if (target.from != e.from || target.to != e.to)
    return edit_error("edge " + std::to_string(edge) + " joins hubs " + std::to_string(e.from) +
                      " -> " + std::to_string(e.to) + " but fat edge " +
                      std::to_string(to_fat_edge) + " joins " + std::to_string(target.from) +
                      " -> " + std::to_string(target.to));
  EdgeAssignment a = assignment_for(e);
  const Edge& with = g.edges[static_cast<std::size_t>(target.members.front())];
  a.with_clip = with.clip;
  a.with_first = with.first;
  a.with_end = with.end;
  return assign_edge(project, features, a, progress);
}

Result<EditOutcome> move_edge_alone(Project& project, const PoseFeatures& features, int edge,
                                    const EditProgress& progress) {
  const FatGraph& g = project.graph;
  if (auto st = check_index(edge, g.edges.size(), "edge", "edges"); !st) return st.error();
  const int current = fat_edge_of(g, edge);
  if (current >= 0 && g.fat_edges[static_cast<std::size_t>(current)].members.size() == 1)
    return edit_error("edge " + std::to_string(edge) + " is already alone in fat edge " +
                      std::to_string(current));
  EdgeAssignment a = assignment_for(g.edges[static_cast<std::size_t>(edge)]);
  a.alone = true;
  return assign_edge(project, features, a, progress);
}

Result<EditOutcome> rebuild(Project& project, const PoseFeatures& features,
                            const EditProgress& progress) {
  return commit_rebuild(project, features, project.graph, progress);
}

Result<EditOutcome> set_thresholds(Project& project, const PoseFeatures& features,
                                   const ThresholdChange& change, const EditProgress& progress) {
  auto positive = [](const std::optional<double>& v) {
    return !v || (std::isfinite(*v) && *v > 0.0);
  };
  if (!positive(change.pose_threshold))
    return edit_error("the pose threshold must be positive and finite");
  if (!positive(change.edge_threshold))
    return edit_error("the edge threshold must be positive and finite");
  if (change.min_matches &&
      (*change.min_matches < kMinMatchesLeast || *change.min_matches > kMaxMinMatches))
    return edit_error("the minimum match count must be between " +
                      std::to_string(kMinMatchesLeast) + " and " + std::to_string(kMaxMinMatches));
  if (change.hubs && (*change.hubs < 0 || *change.hubs > kMaxAutomaticHubs))
    return edit_error("the number of automatic hubs must be between 0 and " +
                      std::to_string(kMaxAutomaticHubs));
  Project changed = project;
  if (change.pose_threshold) changed.pose_threshold = *change.pose_threshold;
  if (change.edge_threshold) changed.edge_threshold = *change.edge_threshold;
  if (change.min_matches) changed.min_matches = *change.min_matches;
  if (change.hubs) changed.hubs = *change.hubs;
  GraphBuildOptions options = graph_build_options(changed);
  options.progress = progress;
  auto built = build_fat_graph(features, options, &project.graph);
  if (!built) return built.error();
  // The thresholds the builder actually used, in the project and its graph.
  if (built->pose_threshold > 0.0) changed.pose_threshold = built->pose_threshold;
  if (built->edge_threshold > 0.0) changed.edge_threshold = built->edge_threshold;
  built->pose_threshold = changed.pose_threshold;
  built->edge_threshold = changed.edge_threshold;
  EditOutcome outcome{lost_names(project.graph, *built)};
  changed.graph = std::move(*built);
  project = std::move(changed);
  return outcome;
}

}  // namespace fg
