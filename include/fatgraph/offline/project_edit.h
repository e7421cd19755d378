// Hand edits of a loaded project (the paper's graph authoring system,
// Shin & Oh section 3): match sets, hub bases, hubs, edge grouping, fat edge
// names and thresholds. `fatgraph edit` and the viewer's author mode both
// call these; neither changes a project's graph any other way.
//
// Every function either succeeds or leaves the project exactly as it was.
// Frames are global (project.h); hub, edge and fat edge numbers are indices
// into project.graph. The edits that change hubs or edge grouping rebuild
// the edges and fat edges from `features` (build_project_features of the
// project's clips); fat edge names follow one rule through every rebuild,
// the one of rebuild_edges (graph_builder.h). Nothing here touches a file:
// save_project writes the result.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"

namespace fg {

// Fraction done in (0, 1]; may be empty.
using EditProgress = std::function<void(double)>;

// What a rebuild could not keep: names of fat edges whose edges no rebuilt
// fat edge holds any more (e.g. after a base moved), so that a caller can
// say so instead of dropping them silently.
struct EditOutcome {
  std::vector<std::string> lost_names;
};

// Names fat edge `fat_edge` `name` (empty clears it). Needs no features and
// rebuilds nothing. Refuses: an index out of range, a name another fat edge
// already has.
[[nodiscard]] Status rename_fat_edge(Project& project, int fat_edge, std::string_view name);

// Adds `frame` to hub `hub`'s match set by hand (kept through rebuilds with
// the same base: Hub::added, or un-doing an earlier removal), then rebuilds
// the edges. Refuses: a hub or frame out of range, a frame already a match.
[[nodiscard]] Result<EditOutcome> add_match(Project& project, const PoseFeatures& features, int hub,
                                            int frame, const EditProgress& progress = {});

// Removes match `frame` from hub `hub` by hand (Hub::removed, or un-doing an
// earlier addition), then rebuilds the edges. Refuses: a hub or frame out of
// range, a frame that is not a match, the hub's base (set_base moves it).
[[nodiscard]] Result<EditOutcome> remove_match(Project& project, const PoseFeatures& features,
                                               int hub, int frame,
                                               const EditProgress& progress = {});

// Moves match `from` of hub `hub` to frame `to` (a removal and an addition),
// then rebuilds the edges. Refuses what remove_match refuses for `from` and
// what add_match refuses for `to`.
[[nodiscard]] Result<EditOutcome> move_match(Project& project, const PoseFeatures& features,
                                             int hub, int from, int to,
                                             const EditProgress& progress = {});

// Gives hub `hub` the base `frame` (a user base), recomputes its match set
// with the project's pose threshold and minimum gap (its hand edits belong
// to the old base and are dropped), then rebuilds the edges. Refuses: a hub
// or frame out of range, a frame that is another hub's base.
[[nodiscard]] Result<EditOutcome> set_base(Project& project, const PoseFeatures& features, int hub,
                                           int frame, const EditProgress& progress = {});

// Appends a hub with the user base `frame` and its match set, then rebuilds
// the edges; the new hub is the last (index hubs.size() - 1 after the call).
// Refuses: a frame out of range, a frame that is already a hub's base.
[[nodiscard]] Result<EditOutcome> add_hub(Project& project, const PoseFeatures& features, int frame,
                                          const EditProgress& progress = {});

// Removes hub `hub` (later hubs move down one index), then rebuilds the
// edges: the edges that ended at its frames join their neighbours. Refuses:
// a hub out of range.
[[nodiscard]] Result<EditOutcome> remove_hub(Project& project, const PoseFeatures& features,
                                             int hub, const EditProgress& progress = {});

// Moves edge `edge` into fat edge `to_fat_edge` (which must join the same
// ordered pair of hubs), recorded as an EdgeAssignment that later rebuilds
// re-apply, then rebuilds the edges. Refuses: an edge or fat edge out of
// range, the fat edge that already holds the edge, a fat edge joining other
// hubs.
[[nodiscard]] Result<EditOutcome> move_edge(Project& project, const PoseFeatures& features,
                                            int edge, int to_fat_edge,
                                            const EditProgress& progress = {});

// Gives edge `edge` a fat edge of its own (recorded like move_edge), then
// rebuilds the edges. Refuses: an edge out of range, an edge already alone.
[[nodiscard]] Result<EditOutcome> move_edge_alone(Project& project, const PoseFeatures& features,
                                                  int edge, const EditProgress& progress = {});

// Recomputes the edges and fat edges for the hubs as they are, with the
// project's edge threshold (re-applying edge assignments). No refusal but
// the features' own errors.
[[nodiscard]] Result<EditOutcome> rebuild(Project& project, const PoseFeatures& features,
                                          const EditProgress& progress = {});

// Build settings to change; unset ones keep the project's value.
struct ThresholdChange {
  std::optional<double> pose_threshold;  // positive, finite
  std::optional<double> edge_threshold;  // positive, finite
  std::optional<int> min_matches;        // kMinMatchesLeast..kMaxMinMatches
  std::optional<int> hubs;               // 0..kMaxAutomaticHubs; 0 = as many as qualify
};

// Changes the build settings and rebuilds the whole graph (hubs found again;
// user bases, hand edits of hubs whose base stays, edge assignments and
// names kept). The project's thresholds and its graph's copies
// (FatGraph::pose_threshold / edge_threshold) are set here together to the
// values the builder used. Refuses: a threshold that is not positive and
// finite, a negative min_matches, hubs out of range.
[[nodiscard]] Result<EditOutcome> set_thresholds(Project& project, const PoseFeatures& features,
                                                 const ThresholdChange& change,
                                                 const EditProgress& progress = {});

}  // namespace fg
