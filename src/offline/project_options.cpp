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
#include "fatgraph/io/motion_files.h"
#include "fatgraph/io/rest_pose.h"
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
  auto pairs = find_mirror_pairs(m->motion.skeleton, clip.path, project.joint_map);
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

Result<RestPoseRef> parse_rest_pose(const std::string& text) {
  const auto colon = text.rfind(':');
  const auto bad = [&](const std::string& why) {
    return Error{"", 0, "rest pose '" + text + "': " + why, ErrorCode::kInvalidArgument,
                 "rest_pose"};
  };
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return bad("expected FILE:FRAME (a frame of the file at its own rate)");
  int frame = 0;
  const std::string digits = text.substr(colon + 1);
  if (digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return bad("the frame after the last ':' must be a whole number");
  frame = std::stoi(digits);
  const MotionInput in = split_motion_input(text.substr(0, colon));
  RestPoseRef r;
  r.path = std::filesystem::absolute(in.file).lexically_normal().string();
  r.path_absolute = std::filesystem::path(in.file).is_absolute();
  r.take = in.take;
  r.frame = frame;
  return r;
}

namespace {

// The project's rest poses applied to `skeleton` where it is their rig.
// `used[k]` records that pose k found one.
void apply_rest_poses(const std::vector<Motion>& poses, const std::vector<RestPoseRef>& refs,
                      Skeleton& skeleton, std::vector<bool>& used) {
  for (std::size_t k = 0; k < poses.size(); ++k)
    if (same_rig(skeleton, poses[k].skeleton) && set_rest_pose(skeleton, poses[k], refs[k].frame))
      used[k] = true;
}

}  // namespace

Result<std::vector<MappingReport>> map_project_clips(const Project& project,
                                                     std::vector<Motion>& clips) {
  if (clips.empty()) return std::vector<MappingReport>{};
  auto character = project_character_skeleton(project, clips.front());
  if (!character) return character.error();
  if (!project.rest_poses.empty()) {
    std::vector<Motion> poses;
    for (const RestPoseRef& r : project.rest_poses) {
      ImportOptions o;
      o.take = r.take;
      auto pose = import_motion(r.path, o);
      if (!pose) return pose.error();
      if (r.frame >= pose->motion.frame_count)
        return Error{r.path, 0,
                     "rest pose frame " + std::to_string(r.frame) +
                         " is out of range (the file has " +
                         std::to_string(pose->motion.frame_count) + " frames)",
                     ErrorCode::kInvalidArgument, "rest_pose"};
      poses.push_back(std::move(pose->motion));
    }
    std::vector<bool> used(poses.size(), false);
    apply_rest_poses(poses, project.rest_poses, *character, used);
    for (Motion& clip : clips) apply_rest_poses(poses, project.rest_poses, clip.skeleton, used);
    for (std::size_t k = 0; k < poses.size(); ++k)
      if (!used[k])
        return Error{project.rest_poses[k].path, 0,
                     "this rest pose is of no rig in the project: neither the character skeleton "
                     "nor any clip has its joints",
                     ErrorCode::kInvalidArgument, "rest_pose"};
  }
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
  o.contacts = project.match_contacts;
  return o;
}

Result<PoseFeatures> build_project_features(const Project& project,
                                            const std::vector<Motion>& clips) {
  std::vector<const Motion*> ptrs;
  ptrs.reserve(clips.size());
  for (const Motion& m : clips) ptrs.push_back(&m);
  return PoseFeatures::build(ptrs, feature_options(project));
}

std::vector<int> mirror_clips(const Project& project) {
  std::vector<int> partner(project.clips.size(), -1);
  bool any = false;
  for (std::size_t a = 0; a < project.clips.size(); ++a)
    for (std::size_t b = 0; b < project.clips.size(); ++b) {
      const ProjectClip& x = project.clips[a];
      const ProjectClip& y = project.clips[b];
      if (x.mirrored != y.mirrored && x.path == y.path && x.take == y.take) {
        partner[a] = static_cast<int>(b);
        any = true;
      }
    }
  if (!any) partner.clear();
  return partner;
}

GraphBuildOptions graph_build_options(const Project& project) {
  GraphBuildOptions o;
  o.pose_threshold = project.pose_threshold;
  o.edge_threshold = project.edge_threshold;
  o.hubs = project.hubs;
  o.min_matches = project.min_matches;
  o.min_gap_s = project.min_gap_s;
  o.match_contacts = project.match_contacts;
  for (const Hub& h : project.graph.hubs)
    if (h.user_base) o.base_frames.push_back(h.base);
  if (project.mirror_hubs) o.mirror_clip = mirror_clips(project);
  return o;
}

int min_gap_frames(const Project& project) {
  const double s = project.min_gap_s > 0.0 ? project.min_gap_s : kDefaultMinGapSeconds;
  // Clamped in double first: an unvalidated project must not overflow lround.
  return static_cast<int>(std::lround(std::clamp(s * project.fps, 1.0, 1e9)));
}

}  // namespace fg
