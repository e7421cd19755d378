// Author mode without the drawing (the paper's graph authoring system,
// Shin & Oh section 3, Figure 1): a loaded project with its clips and pose
// features, what the timelines show (hub frames, segments by fat edge), the
// scrubbed frame's pose, the selection, and the edits, which all go through
// offline/project_edit.h. The window draws it (author_view); tests drive it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/core/transform.h"
#include "fatgraph/offline/build.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/project_edit.h"

namespace fg::viewer {

// One segment of a clip's timeline: an edge (local frames [first, end), as
// in fat_graph.h) and the fat edge that holds it (-1: none).
struct TimelineSegment {
  int edge = 0;
  int first = 0, end = 0;
  int fat_edge = -1;
};

// A hub frame on a clip's timeline (local frame).
struct TimelineMark {
  int hub = 0;
  int frame = 0;
  bool base = false;
};

struct ClipTimeline {
  std::string name;  // the clip's file stem
  int frames = 0;
  std::vector<TimelineSegment> segments;
  std::vector<TimelineMark> marks;
};

class AuthorModel {
 public:
  // Loads the project, imports its clips and builds the pose features.
  [[nodiscard]] static Result<AuthorModel> open(const std::string& path);
  // A project just built from motion files (offline/build.h), saved to
  // `save_path` by save(); empty: save() refuses, saying so.
  [[nodiscard]] static AuthorModel from_build(BuiltProject built, std::string save_path);

  const Project& project() const { return project_; }
  const std::string& path() const { return path_; }
  const std::vector<Motion>& clips() const { return clips_; }
  // The pose features of the clips: fixed once opened (edits change the
  // graph only), so a compile on another thread may read them.
  const PoseFeatures& features() const { return features_; }
  // Counts the edits that changed the project (not saves): a view that
  // compiled the graph at one revision knows when it is out of date.
  std::uint64_t revision() const { return revision_; }

  // One timeline per clip, from the current graph.
  std::vector<ClipTimeline> timelines() const;

  // The scrubbed frame: clip and local frame (clamped into the clip).
  void scrub(int clip, int frame);
  // The same for a global frame (0 <= frame < the corpus' frames).
  void scrub_global(int frame);
  int clip() const { return clip_; }
  int frame() const { return frame_; }
  int global_frame() const;
  // World transforms of every joint of the scrubbed clip at that frame.
  std::vector<Transform> pose() const;
  const Skeleton& skeleton() const { return clips_[static_cast<std::size_t>(clip_)].skeleton; }

  // Selections the edits act on; -1 = none. Out-of-range values select none.
  void select_hub(int hub);
  int selected_hub() const { return hub_; }
  void select_edge(int edge);
  int selected_edge() const { return edge_; }

  // Edits of the selected hub at local frames of the scrubbed clip, and of
  // the selected edge; each goes through project_edit.h and leaves the
  // project unchanged when refused. The message says what happened.
  [[nodiscard]] Status add_match(int clip, int frame);
  [[nodiscard]] Status remove_match(int clip, int frame);
  [[nodiscard]] Status move_match(int clip, int from, int to);
  [[nodiscard]] Status set_base(int clip, int frame);
  [[nodiscard]] Status add_hub(int clip, int frame);
  [[nodiscard]] Status remove_hub();
  [[nodiscard]] Status move_edge(int to_fat_edge);
  [[nodiscard]] Status move_edge_alone();
  [[nodiscard]] Status rename(int fat_edge, const std::string& name);
  // Sets both thresholds and rebuilds the whole graph.
  [[nodiscard]] Status rebuild(double pose_threshold, double edge_threshold);
  // Writes the project atomically, refusing when another program saved it
  // since it was opened or last saved here.
  [[nodiscard]] Status save();

  bool dirty() const { return dirty_; }
  const std::string& message() const { return message_; }

 private:
  AuthorModel() = default;
  Status done(const Result<EditOutcome>& outcome, const std::string& what);
  Status done(const Status& status, const std::string& what);
  int global(int clip, int frame) const;
  void clamp_selection();

  std::string path_;
  FileStamp stamp_;
  Project project_;
  std::vector<Motion> clips_;
  PoseFeatures features_;
  int clip_ = 0, frame_ = 0;
  int hub_ = -1, edge_ = -1;
  bool dirty_ = false;
  bool saved_once_ = false;  // stamp_ describes the file (opened or saved)
  std::uint64_t revision_ = 0;
  std::string message_;
};

}  // namespace fg::viewer
