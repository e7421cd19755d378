// The authored structure of a fat graph (Shin & Oh, section 3): hub nodes
// with their match sets, the edges (motion segments between consecutive hub
// frames of a clip), and the fat edges that group similar edges joining the
// same ordered pair of hubs.
//
// Frames are global indices into the corpus as PoseFeatures numbers them
// (clips back to back, at the working rate). These are plain, editable
// structs; the project file (project.h) stores them and the compiler will
// turn them into the runtime asset.
//
// Frame ranges: every frame range in fatgraph is half-open, [first, end):
// `first` is its first frame, `end` one past its last, its length is
// `end - first`. A segment (an Edge) starts on a hub frame, `first`, and
// ends on one, `end - 1`. (The project file alone writes the inclusive last
// frame, under its key "last"; see docs/project_file.md.)
#pragma once

#include <string>
#include <vector>

namespace fg {

struct Hub {
  // The base pose: a global frame.
  int base = 0;
  // Global frames whose pose matches the base (sorted, includes `base`):
  // local minima of D(base, t) along t under the pose threshold, at least
  // the minimum gap apart, after the user's edits below.
  std::vector<int> matches;
  // The user's edits, kept through a rebuild with the same base: frames
  // added by hand (always in `matches`) and frames removed by hand (never).
  std::vector<int> added;
  std::vector<int> removed;
  // Whether the user chose the base (--base) rather than the search.
  bool user_base = false;
};

// A motion segment: frames [first, end) of one clip (global frames; `first`
// and `end - 1` are hub frames, end - 1 > first), from hub `from` to hub `to`
// (self-loops are normal: a walk cycle leaves the hub and comes back to it).
struct Edge {
  int clip = 0;
  int first = 0;
  int end = 0;
  int from = 0;
  int to = 0;
};

// Edges joining the same ordered pair of hubs that are close enough to be
// blended. `members` are indices into FatGraph::edges.
struct FatEdge {
  int from = 0;
  int to = 0;
  std::vector<int> members;
  std::string name;  // user-given, e.g. "walk" or "kick_left_high"; may be empty
};

// A user's decision about an edge's group, kept through rebuilds that keep
// the hubs: the edge (identified by clip and frame range) goes into the fat
// edge that holds edge `with` (same identification), or, when `alone`, into
// a fat edge of its own.
struct EdgeAssignment {
  int clip = 0, first = 0, end = 0;  // the edge moved
  bool alone = false;
  int with_clip = 0, with_first = 0, with_end = 0;  // an edge of the target group
};

struct FatGraph {
  std::vector<Hub> hubs;
  std::vector<Edge> edges;
  std::vector<FatEdge> fat_edges;
  std::vector<EdgeAssignment> assignments;
  // Segment distance between the members of each fat edge is at most this
  // (with single linkage: every member has a neighbour that close).
  double edge_threshold = 0.0;
  double pose_threshold = 0.0;
};

// The fat edge holding edge e, or -1.
int fat_edge_of(const FatGraph& graph, int edge);

}  // namespace fg
