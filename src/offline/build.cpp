#include "fatgraph/offline/build.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "fatgraph/core/body_root.h"
#include "fatgraph/io/joint_map.h"
#include "fatgraph/io/mirror.h"
#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/frame_ref.h"
#include "fatgraph/offline/graph_parts.h"

namespace fg {

namespace {

namespace fs = std::filesystem;

// The clips of a build as a project's clips (so that a base reads
// CLIP:FRAME with the parser the project editor uses).
// The clips as the project records them: the files, then (with `mirror`)
// their mirror images.
Project project_of_clips(const std::vector<std::string>& files, bool mirror,
                         const ImportOptions& import, const PoseFeatures& features) {
  Project p;
  const std::size_t clips = files.size() * (mirror ? 2 : 1);
  for (std::size_t c = 0; c < clips; ++c) {
    ProjectClip clip;
    const std::string& file = files[c % files.size()];
    clip.mirrored = c >= files.size();
    const MotionInput in = split_motion_input(file);
    clip.path = fs::absolute(in.file).lexically_normal().string();
    clip.path_absolute = fs::path(in.file).is_absolute();
    clip.take = in.take;
    clip.scale = import.scale;
    clip.source_fps = import.source_fps;
    if (!import.asf_path.empty()) {
      clip.asf = fs::absolute(import.asf_path).lexically_normal().string();
      clip.asf_absolute = fs::path(import.asf_path).is_absolute();
    }
    clip.frames =
        features.clip_first(static_cast<int>(c) + 1) - features.clip_first(static_cast<int>(c));
    p.clips.push_back(std::move(clip));
  }
  return p;
}

// The warning for a largest loop under kThinLoopShare of the motion, or "".
std::string thin_loop_warning(const FatGraph& graph, long long frames) {
  const std::vector<GraphPart> parts = strongly_connected_parts(graph, frames);
  const double share = parts.empty() ? 0.0 : parts[0].share;
  if (share >= kThinLoopShare) return {};
  const std::string what = parts.empty() ? "no cycle at all"
                                         : std::to_string(parts[0].segments) +
                                               (parts[0].segments == 1 ? " segment" : " segments");
  char line[512];
  std::snprintf(line, sizeof line,
                "the largest loop a character can play holds %.0f%% of the motion (%s): the "
                "takes rarely come back to a pose within the pose threshold %g. A larger pose "
                "threshold or base frames you choose join more of them (docs/graph.md, \"Short "
                "takes\").",
                100.0 * share, what.c_str(), graph.pose_threshold);
  return line;
}

}  // namespace

Result<BuiltProject> build_project(const BuildRequest& request) {
  const std::vector<std::string>& files = request.files;
  if (files.empty())
    return Error{"", 0, "a build needs at least one motion file", ErrorCode::kInvalidArgument,
                 "files"};
  if (request.mirror_hubs && !request.mirror)
    return Error{"", 0, "mirrored hubs need the mirrored clips: add --mirror",
                 ErrorCode::kInvalidArgument, "mirror_hubs"};
  const auto progress = [&](std::string_view stage, double fraction) {
    if (request.stage_progress) request.stage_progress(stage, fraction);
  };
  BuiltProject built;
  progress(kStageLoad, 0.0);
  for (std::size_t k = 0; k < files.size(); ++k) {
    auto m = import_motion(files[k], request.import);
    if (!m) return m.error();
    built.clips.push_back(std::move(m->motion));
    progress(kStageLoad, static_cast<double>(k + 1) / static_cast<double>(files.size()));
  }
  // One character skeleton: every clip is mapped onto it.
  Project& p = built.project;
  if (!request.skeleton.empty()) {
    p.skeleton = fs::absolute(request.skeleton).lexically_normal().string();
    p.skeleton_absolute = fs::path(request.skeleton).is_absolute();
    p.skeleton_scale = request.import.scale;
  }
  if (!request.joint_map.empty()) {
    auto map = read_joint_map(request.joint_map);
    if (!map) return map.error();
    p.joint_map = std::move(map).value();
  }
  if (request.mirror)
    for (std::size_t k = 0; k < files.size(); ++k) {
      auto pairs = find_mirror_pairs(built.clips[k].skeleton, files[k], p.joint_map);
      if (!pairs) return pairs.error();
      built.clips.push_back(mirror_motion(built.clips[k], *pairs));
    }
  for (const std::string& text : request.rest_poses) {
    auto pose = parse_rest_pose(text);
    if (!pose) return pose.error();
    p.rest_poses.push_back(std::move(*pose));
  }
  auto mapping = map_project_clips(p, built.clips);
  if (!mapping) return mapping.error();
  built.mapping = std::move(*mapping);

  progress(kStageFeatures, 0.0);
  built.options.hubs = request.hubs;
  built.options.min_matches = request.min_matches;
  built.options.min_gap_s = request.min_gap_s;
  built.options.pool = request.pool;
  built.options.stage_progress = request.stage_progress;
  const BuildProfileSettings profile = build_profile_settings(request.profile);
  std::vector<double> joint_weights;
  if (profile.legs_only) {
    joint_weights = leg_chain_weights(built.clips[0].skeleton, find_body_root(built.clips[0]));
    if (joint_weights.empty())
      return Error{files[0], 0,
                   std::string("the ") + build_profile_name(request.profile) +
                       " profile needs a left and a right foot (joints named foot, toe or ankle "
                       "with a left/right prefix); found none on one side",
                   ErrorCode::kInvalidInput, "profile"};
  }
  // The profile's thresholds unless the request gives its own.
  built.options.pose_threshold = request.pose_threshold.value_or(profile.pose_threshold);
  built.options.edge_threshold = request.edge_threshold.value_or(profile.edge_threshold);
  std::vector<const Motion*> pointers;
  for (const Motion& m : built.clips) pointers.push_back(&m);
  PoseFeatureOptions fo;
  fo.window = request.window;
  fo.joint_weights = joint_weights;
  built.options.match_contacts = request.match_contacts.value_or(profile.match_contacts);
  fo.contacts = built.options.match_contacts;
  auto features = PoseFeatures::build(pointers, fo);
  if (!features) return features.error();
  built.features = std::move(*features);
  progress(kStageFeatures, 1.0);

  const Project refs = project_of_clips(files, request.mirror, request.import, built.features);
  for (const std::string& b : request.bases) {
    auto g = parse_frame_ref(refs, b);
    if (!g)
      return with_code(Error{"", 0, "base " + g.error().message}, ErrorCode::kInvalidArgument,
                       "base");
    if (std::find(built.options.base_frames.begin(), built.options.base_frames.end(), *g) !=
        built.options.base_frames.end())
      return Error{"", 0,
                   "base " + b + ": frame " + format_frame_ref(refs, *g) +
                       " is already a base (each hub needs its own)",
                   ErrorCode::kInvalidArgument, "base"};
    built.options.base_frames.push_back(*g);
  }
  if (request.mirror_hubs) built.options.mirror_clip = mirror_clips(refs);
  auto graph = build_fat_graph(built.features, built.options);
  if (!graph) return graph.error();

  // The project to save: the clips with their import settings and root
  // scales, the character, the metric and thresholds used, the graph.
  Project clips = project_of_clips(files, request.mirror, request.import, built.features);
  p.clips = std::move(clips.clips);
  for (std::size_t c = 0; c < p.clips.size() && c < built.mapping.size(); ++c)
    p.clips[c].root_scale = built.mapping[c].root_scale;
  p.fps = request.import.fps.value_or(30.0);
  p.window = built.features.window();
  p.height = built.features.height();
  p.joint_weights = joint_weights;
  p.pose_threshold = graph->pose_threshold;
  p.edge_threshold = graph->edge_threshold;
  p.hubs = built.options.hubs;
  p.min_matches = built.options.min_matches;
  p.min_gap_s = built.options.min_gap_s;
  p.mirror_hubs = request.mirror_hubs;
  p.match_contacts = built.options.match_contacts;
  p.graph = std::move(*graph);
  if (std::string w = thin_loop_warning(p.graph, built.features.frame_count()); !w.empty())
    built.warnings.push_back(std::move(w));
  built.options.stage_progress = {};
  built.options.pool = nullptr;  // the caller's, not kept
  return built;
}

}  // namespace fg
