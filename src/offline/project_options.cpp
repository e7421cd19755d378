// What the build steps take from a project: each clip's import options, the
// clips imported and mapped onto the character skeleton (checked against the
// frame counts and root scales of the last build), the pose metric and the
// graph settings.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <sstream>
#include <utility>
#include <vector>

#include "fatgraph/io/mirror.h"
#include "fatgraph/offline/project.h"

namespace fg {

std::string clip_name(const ProjectClip& clip) {
  const std::string stem = std::filesystem::path(clip.path).stem().string();
  return (clip.take.empty() ? stem : stem + ":" + clip.take) + (clip.mirrored ? "~m" : "");
}

Result<Motion> import_project_clip(const Project& project, const ProjectClip& clip) {
  auto m = import_motion(clip.path, clip_import_options(project, clip));
  if (!m) return m.error();
  if (!clip.mirrored) return std::move(m->motion);
  auto pairs = find_mirror_pairs(m->motion.skeleton, clip.path);
  if (!pairs) return pairs.error();
  return mirror_motion(m->motion, *pairs);
}

ImportOptions clip_import_options(const Project& project, const ProjectClip& clip) {
  ImportOptions o;
  o.scale = clip.scale;
  o.fps = project.fps;
  o.source_fps = clip.source_fps;
  o.asf_path = clip.asf;
  o.take = clip.take;
  return o;
}

Result<std::vector<Motion>> import_project_clips(const Project& project,
                                                 const std::function<void(double)>& progress) {
  std::vector<Motion> out;
  out.reserve(project.clips.size());
  for (std::size_t c = 0; c < project.clips.size(); ++c) {
    const ProjectClip& clip = project.clips[c];
    auto m = import_project_clip(project, clip);
    if (!m) return m.error();
    if (clip.frames > 0 && m->frame_count != clip.frames) {
      std::ostringstream msg;
      msg << "gives " << m->frame_count << " frames at " << project.fps
          << " fps but the project (clip " << c << ") was built with " << clip.frames
          << "; the file changed since the build (build the project again)";
      return Error{clip.path, 0, msg.str()};
    }
    out.push_back(std::move(*m));
    if (progress) progress(static_cast<double>(c + 1) / static_cast<double>(project.clips.size()));
  }
  auto reports = map_project_clips(project, out);
  if (!reports) return reports.error();
  for (std::size_t c = 0; c < project.clips.size(); ++c) {
    const double built = project.clips[c].root_scale, now = (*reports)[c].root_scale;
    if (built > 0.0 && std::fabs(now - built) > 1e-6 * built) {
      std::ostringstream msg;
      msg.precision(7);
      msg << "maps onto the character skeleton with root scale " << now << " but the project (clip "
          << c << ") was built with " << built
          << "; the clip's or the character's skeleton changed since the build (build the "
             "project again)";
      return Error{project.clips[c].path, 0, msg.str()};
    }
  }
  return out;
}

Result<Skeleton> project_character_skeleton(const Project& project, const Motion& first_clip) {
  if (project.skeleton.empty()) return character_skeleton(first_clip);
  ImportOptions o;
  o.scale = project.skeleton_scale;
  return import_character_skeleton(project.skeleton, o);
}

Result<std::vector<MappingReport>> map_project_clips(const Project& project,
                                                     std::vector<Motion>& clips) {
  if (clips.empty()) return std::vector<MappingReport>{};
  auto character = project_character_skeleton(project, clips.front());
  if (!character) return character.error();
  if (Status s = check_joint_map_targets(project.joint_map, *character); !s) return s.error();
  std::vector<MappingReport> reports;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    auto mapped = map_onto_character(std::move(clips[c]), *character, project.joint_map);
    if (!mapped) {
      Error e = mapped.error();
      if (c < project.clips.size())
        e.file = project.clips[c].path;  // the clip as the user named it
      return e;
    }
    clips[c] = std::move(mapped->motion);
    reports.push_back(std::move(mapped->report));
  }
  return reports;
}

PoseFeatureOptions feature_options(const Project& project) {
  PoseFeatureOptions o;
  o.window = project.window;
  o.joint_weights = project.joint_weights;
  o.height = project.height;
  return o;
}

Result<PoseFeatures> build_project_features(const Project& project,
                                            const std::vector<Motion>& clips) {
  std::vector<const Motion*> ptrs;
  ptrs.reserve(clips.size());
  for (const Motion& m : clips) ptrs.push_back(&m);
  return PoseFeatures::build(ptrs, feature_options(project));
}

GraphBuildOptions graph_build_options(const Project& project) {
  GraphBuildOptions o;
  o.pose_threshold = project.pose_threshold;
  o.edge_threshold = project.edge_threshold;
  o.hubs = project.hubs;
  o.min_matches = project.min_matches;
  o.min_gap_s = project.min_gap_s;
  for (const Hub& h : project.graph.hubs)
    if (h.user_base) o.base_frames.push_back(h.base);
  return o;
}

int min_gap_frames(const Project& project) {
  const double s = project.min_gap_s > 0.0 ? project.min_gap_s : kDefaultMinGapSeconds;
  // Clamped in double first: an unvalidated project must not overflow lround.
  return static_cast<int>(std::lround(std::clamp(s * project.fps, 1.0, 1e9)));
}

}  // namespace fg
