#include "author_model.h"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "fatgraph/core/forward_kinematics.h"

namespace fg::viewer {

namespace {

// Same bound as the project loader's (a project file is small).
constexpr std::uint64_t kMaxProjectBytes = 256ull << 20;

}  // namespace

Result<AuthorModel> AuthorModel::open(const std::string& path) {
  AuthorModel m;
  m.path_ = path;
  auto project = load_project(path, &m.stamp_);
  if (!project) return project.error();
  m.project_ = std::move(*project);
  auto clips = import_project_clips(m.project_);
  if (!clips) return clips.error();
  m.clips_ = std::move(*clips);
  auto features = build_project_features(m.project_, m.clips_);
  if (!features) return features.error();
  m.features_ = std::move(*features);
  if (!m.project_.graph.hubs.empty()) m.hub_ = 0;
  m.saved_once_ = true;
  m.message_ = "opened " + path;
  return m;
}

AuthorModel AuthorModel::from_build(BuiltProject built, std::string save_path) {
  AuthorModel m;
  m.path_ = std::move(save_path);
  m.project_ = std::move(built.project);
  m.clips_ = std::move(built.clips);
  m.features_ = std::move(built.features);
  if (!m.project_.graph.hubs.empty()) m.hub_ = 0;
  // Not on disk yet: the first save creates the file.
  m.dirty_ = true;
  m.message_ = "built from " + std::to_string(m.clips_.size()) + " motion file(s)";
  return m;
}

std::vector<ClipTimeline> AuthorModel::timelines() const {
  const std::vector<int> first = clip_first_frames(project_);
  std::vector<ClipTimeline> out(project_.clips.size());
  for (std::size_t c = 0; c < out.size(); ++c) {
    out[c].name = clip_name(project_.clips[c]);
    out[c].frames = project_.clips[c].frames;
  }
  const FatGraph& g = project_.graph;
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& edge = g.edges[e];
    const int base = first[static_cast<std::size_t>(edge.clip)];
    out[static_cast<std::size_t>(edge.clip)].segments.push_back(
        {static_cast<int>(e), edge.first - base, edge.end - base,
         fat_edge_of(g, static_cast<int>(e))});
  }
  for (std::size_t h = 0; h < g.hubs.size(); ++h)
    for (int m : g.hubs[h].matches) {
      const int c = features_.clip_of(m);
      out[static_cast<std::size_t>(c)].marks.push_back(
          {static_cast<int>(h), m - first[static_cast<std::size_t>(c)], m == g.hubs[h].base});
    }
  return out;
}

void AuthorModel::scrub(int clip, int frame) {
  clip_ = std::clamp(clip, 0, static_cast<int>(clips_.size()) - 1);
  frame_ = std::clamp(frame, 0, clips_[static_cast<std::size_t>(clip_)].frame_count - 1);
}

void AuthorModel::scrub_global(int frame) {
  if (frame < 0 || frame >= features_.frame_count()) return;
  const int c = features_.clip_of(frame);
  scrub(c, frame - clip_first_frames(project_)[static_cast<std::size_t>(c)]);
}

int AuthorModel::global(int clip, int frame) const {
  const std::vector<int> first = clip_first_frames(project_);
  if (clip < 0 || clip >= static_cast<int>(project_.clips.size())) return -1;
  // A frame outside its clip stays outside the corpus or in the wrong clip;
  // refuse it here so that the edits' message is about this clip.
  if (frame < 0 || frame >= project_.clips[static_cast<std::size_t>(clip)].frames) return -1;
  return first[static_cast<std::size_t>(clip)] + frame;
}

int AuthorModel::global_frame() const { return global(clip_, frame_); }

std::vector<Transform> AuthorModel::pose() const {
  const Motion& m = clips_[static_cast<std::size_t>(clip_)];
  std::vector<Transform> world(static_cast<std::size_t>(m.joint_count()));
  forward_kinematics(m, frame_, world);
  return world;
}

void AuthorModel::select_hub(int hub) {
  hub_ = hub >= 0 && hub < static_cast<int>(project_.graph.hubs.size()) ? hub : -1;
}

void AuthorModel::select_edge(int edge) {
  edge_ = edge >= 0 && edge < static_cast<int>(project_.graph.edges.size()) ? edge : -1;
}

void AuthorModel::clamp_selection() {
  select_hub(hub_);
  select_edge(edge_);
  if (hub_ < 0 && !project_.graph.hubs.empty()) hub_ = 0;
}

Status AuthorModel::done(const Result<EditOutcome>& outcome, const std::string& what) {
  if (!outcome) {
    message_ = outcome.error().message;
    return outcome.error();
  }
  dirty_ = true;
  ++revision_;
  message_ = what;
  for (const std::string& name : outcome->lost_names)
    message_ += "; name '" + name + "' dropped (no fat edge holds its edges)";
  clamp_selection();
  return Ok{};
}

Status AuthorModel::done(const Status& status, const std::string& what) {
  if (!status) {
    message_ = status.error().message;
    return status;
  }
  dirty_ = true;
  ++revision_;
  message_ = what;
  return Ok{};
}

namespace {
Error frame_error(const Project& p, int clip, int frame) {
  if (clip < 0 || clip >= static_cast<int>(p.clips.size()))
    return Error{"", 0,
                 "clip " + std::to_string(clip) + " out of range (" +
                     std::to_string(p.clips.size()) + " clips)"};
  return Error{"", 0,
               "frame " + std::to_string(frame) + " out of range for clip " + std::to_string(clip) +
                   " (0.." + std::to_string(p.clips[static_cast<std::size_t>(clip)].frames - 1) +
                   ")"};
}
}  // namespace

Status AuthorModel::add_match(int clip, int frame) {
  const int f = global(clip, frame);
  if (f < 0) return done(Status(frame_error(project_, clip, frame)), "");
  return done(fg::add_match(project_, features_, hub_, f),
              "added match " + format_frame_ref(project_, f) + " to hub " + std::to_string(hub_));
}

Status AuthorModel::remove_match(int clip, int frame) {
  const int f = global(clip, frame);
  if (f < 0) return done(Status(frame_error(project_, clip, frame)), "");
  return done(
      fg::remove_match(project_, features_, hub_, f),
      "removed match " + format_frame_ref(project_, f) + " from hub " + std::to_string(hub_));
}

Status AuthorModel::move_match(int clip, int from, int to) {
  const int a = global(clip, from), b = global(clip, to);
  if (a < 0) return done(Status(frame_error(project_, clip, from)), "");
  if (b < 0) return done(Status(frame_error(project_, clip, to)), "");
  return done(fg::move_match(project_, features_, hub_, a, b),
              "moved match " + format_frame_ref(project_, a) + " of hub " + std::to_string(hub_) +
                  " to " + format_frame_ref(project_, b));
}

Status AuthorModel::set_base(int clip, int frame) {
  const int f = global(clip, frame);
  if (f < 0) return done(Status(frame_error(project_, clip, frame)), "");
  return done(fg::set_base(project_, features_, hub_, f),
              "hub " + std::to_string(hub_) + " has the base " + format_frame_ref(project_, f));
}

Status AuthorModel::add_hub(int clip, int frame) {
  const int f = global(clip, frame);
  if (f < 0) return done(Status(frame_error(project_, clip, frame)), "");
  Status st =
      done(fg::add_hub(project_, features_, f), "added a hub at " + format_frame_ref(project_, f));
  if (st) hub_ = static_cast<int>(project_.graph.hubs.size()) - 1;
  return st;
}

Status AuthorModel::remove_hub() {
  const int h = hub_;
  return done(fg::remove_hub(project_, features_, h), "removed hub " + std::to_string(h));
}

Status AuthorModel::move_edge(int to_fat_edge) {
  const int e = edge_;
  return done(fg::move_edge(project_, features_, e, to_fat_edge),
              "moved edge " + std::to_string(e) + " into fat edge " + std::to_string(to_fat_edge));
}

Status AuthorModel::move_edge_alone() {
  const int e = edge_;
  return done(fg::move_edge_alone(project_, features_, e),
              "edge " + std::to_string(e) + " has a fat edge of its own");
}

Status AuthorModel::rename(int fat_edge, const std::string& name) {
  return done(rename_fat_edge(project_, fat_edge, name),
              "fat edge " + std::to_string(fat_edge) + " is '" + name + "'");
}

Status AuthorModel::rebuild(double pose_threshold, double edge_threshold) {
  ThresholdChange change;
  change.pose_threshold = pose_threshold;
  change.edge_threshold = edge_threshold;
  const Result<EditOutcome> outcome = set_thresholds(project_, features_, change, {});
  return done(outcome, "rebuilt: " + std::to_string(project_.graph.hubs.size()) + " hub(s), " +
                           std::to_string(project_.graph.fat_edges.size()) + " fat edge(s)");
}

Status AuthorModel::save() {
  if (path_.empty()) {
    message_ =
        "built from motion files: no project file to save to (open the viewer with -o FILE.fgproj)";
    return Error{"", 0, message_, ErrorCode::kInvalidArgument, "output"};
  }
  // Not saved yet (built from motion files): written as `fatgraph build -o`
  // writes it; after that, refused if another program saved it meanwhile.
  if (Status st = save_project(path_, project_, saved_once_ ? &stamp_ : nullptr); !st) {
    message_ = st.error().to_string();
    return st;
  }
  // The file is now ours: the next save checks against this one.
  if (auto read = read_regular_file(path_, kMaxProjectBytes, &stamp_); !read) {
    message_ = read.error().to_string();
    return read.error();
  }
  dirty_ = false;
  saved_once_ = true;
  message_ = "saved " + path_;
  return Ok{};
}

}  // namespace fg::viewer
