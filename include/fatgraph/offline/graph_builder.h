// Building a fat graph from a corpus (Shin & Oh, section 3; DESIGN.md steps
// 4-6): hub nodes from match sets, edges between consecutive hub frames of
// each clip, fat edges by single-linkage grouping under the DTW segment
// distance.
#pragma once

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/pose_features.h"

namespace fg {

// Defaults, measured on ../shared/mocap (docs/graph.md says how): poses of
// the same gait phase in different cycles sit 0.01-0.04 apart in D (RMS joint
// distance over height), different phases 0.1 and more.
inline constexpr double kDefaultPoseThreshold = 0.05;
// Edge distance is the RMS of D along the DTW correspondence, on the same
// scale as the pose threshold.
inline constexpr double kDefaultEdgeThreshold = 0.07;
inline constexpr double kDefaultMinGapSeconds = 0.3;
// A fat edge's longest member is at most this many times its shortest
// (durations between hub frames). Blending time-warps every member onto one
// reference, so members must be one action at one tempo: a step and two
// steps, or a short wait and a wait three times as long, are not. Single
// linkage alone chains them (10 -> 20 -> 40 frames through members each
// within a factor 2 of the next); the bound holds for the whole group.
// docs/graph.md has the measurements that chose 1.75.
inline constexpr double kMaxFatEdgeLengthRatio = 1.75;
// Longest minimum gap accepted (seconds): keeps the gap in frames an int.
inline constexpr double kMaxMinGapSeconds = 3600.0;
// Most automatic hubs a build may ask for (GraphBuildOptions::hubs), and
// the most it finds when left to itself (hubs = 0).
inline constexpr int kMaxAutomaticHubs = 64;
inline constexpr int kMostHubsFound = 16;
// Match counts a hub needs (GraphBuildOptions::min_matches): the default,
// and the bounds a caller may set. Two matches in one clip make one edge.
inline constexpr int kDefaultMinMatches = 3;
inline constexpr int kMinMatchesLeast = 2;
inline constexpr int kMaxMinMatches = 1000000;
// Without an explicit min_matches, the share of the first hub's matches an
// automatic hub after it needs.
inline constexpr double kLaterHubShare = 0.2;

// The stages of build_fat_graph, in order, as stage_progress names them.
inline constexpr std::string_view kStageMatchSearch = "matrix and match search";
inline constexpr std::string_view kStageHubChoice = "hub choice";
inline constexpr std::string_view kStageGrouping = "DTW and grouping";

// Called with a stage's name and the fraction of it done: 0 when it starts,
// then increasing to 1 when it ends.
using StageProgress = std::function<void(std::string_view stage, double fraction)>;

struct GraphBuildOptions {
  // A frame joins a hub's match set only where its feet's contact labels
  // (PoseFeatures::planted) are the base's: a hub between a foot planted
  // and the same foot swinging joins poses the run time cannot stitch
  // without a slide or a pop (Kovar, Gleicher and Pighin 2002 allow
  // transitions only where the contact states agree). Needs features built
  // with PoseFeatureOptions::contacts; without labels nothing changes.
  bool match_contacts = false;
  // D below which a local minimum joins a match set. [Units] RMS joint
  // distance over the body height. [Limit] > 0, finite.
  double pose_threshold = kDefaultPoseThreshold;
  // Segment distance under which two edges are linked (the RMS of D along
  // the DTW correspondence). [Units] as pose_threshold. [Limit] > 0, finite.
  double edge_threshold = kDefaultEdgeThreshold;
  // Hubs to find automatically after the user's bases: a count, or 0 for as
  // many as have at least min_matches matches, at most kMostHubsFound.
  // [Limit] 0..kMaxAutomaticHubs.
  int hubs = 0;
  // Smallest match set worth a hub. [Limit] kMinMatchesLeast..kMaxMinMatches.
  // Unset: kDefaultMinMatches, and an automatic hub after the first needs
  // kLaterHubShare of the first's matches as well (a handful of clip starts
  // is not a hub); set, it is the one bound for every hub.
  std::optional<int> min_matches;
  // Matches of one hub are at least this far apart; 0 leaves one frame
  // between them. [Units] seconds. [Limit] 0..kMaxMinGapSeconds.
  double min_gap_s = kDefaultMinGapSeconds;
  // Base frames the user chose (global frames); each becomes a hub, in order,
  // before the automatic ones.
  std::vector<int> base_frames;
  // Per clip, the clip that holds its mirror image frame for frame (same
  // length; `build --mirror`), or -1; empty: no pairing. Each automatic
  // hub then comes with its mirror image, the hub whose base is the same
  // frame of the partner clip, with the mirror images of its matches, so
  // that the graph is its own mirror image (`build --mirror-hubs`;
  // docs/graph.md, "Mirrored hubs"); a pose that matches its own mirror
  // image as often as not stays one hub. [Limit] clip_count() entries, each
  // -1 or a clip of the same frame count whose entry names this clip back.
  std::vector<int> mirror_clip;
  // Fraction done in (0, 1]; may be empty.
  std::function<void(double)> progress;
  // Per stage (above); may be empty.
  StageProgress stage_progress;
  // Threads of the distance matrix scan (DistanceRunOptions::pool): nullptr
  // = WorkerPool::shared(), every core. The segment DTWs, small and many,
  // run on the calling thread alone.
  WorkerPool* pool = nullptr;
};

// Builds the graph. With `previous`, hubs whose base frame is unchanged keep
// their hand edits (added / removed matches), and edge assignments whose edges
// still exist are applied again. Errors: a base frame out of range, a
// threshold that is not positive and finite.
Result<FatGraph> build_fat_graph(const PoseFeatures& features, const GraphBuildOptions& options,
                                 const FatGraph* previous = nullptr);

// The match set of one base frame: local minima of D(base, t) along t within
// each clip, below `pose_threshold`, greedily kept from the smallest up so
// that no two are closer than `min_gap_frames`, and with `match_contacts`
// only frames whose contact labels are the base's (GraphBuildOptions).
// Sorted; always holds `base`.
Result<std::vector<int>> find_match_set(const PoseFeatures& features, int base,
                                        double pose_threshold, int min_gap_frames,
                                        bool match_contacts = false);

// Recomputes edges and fat edges for the hubs already in `graph` (after the
// user edited match sets or assignments), with the same thresholds. Names
// carry over by one rule: each rebuilt fat edge, largest first, takes the
// name of the previous fat edge (in `graph` on entry) sharing the most edges
// with it (same clip and frames), each name used once; unshared names go.
Status rebuild_edges(const PoseFeatures& features, FatGraph& graph, double edge_threshold,
                     const std::function<void(double)>& progress = {});

}  // namespace fg
