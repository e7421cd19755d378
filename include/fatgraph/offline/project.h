// The project file `*.fgproj`: everything the authoring steps decided, as
// JSON that people may also edit by hand (docs/project_file.md documents it).
//
// A project holds the source clips with their import settings, the pose
// metric settings, the thresholds actually used for the last build, the
// authored FatGraph and the parameterization settings.
//
// Frames. In memory every frame is global, numbered as PoseFeatures numbers
// them: clip 0's frames at the working rate, then clip 1's, and so on, with
// clip c starting at the sum of clips[0..c).frames. In the file each frame is
// written as {"clip": c, "frame": local frame}, which stays readable and
// survives adding a clip at the end (frame_ref.h: clip_first_frames() and
// the "CLIP:FRAME" text form).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/io/character_mapping.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/frame_ref.h"  // clip_first_frames, CLIP:FRAME text
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/offline/pose_features.h"

namespace fg {

inline constexpr const char* kProjectFormat = "fatgraph-project";
// The newest project version this build reads and the one it writes.
inline constexpr int kProjectVersion = 1;

struct ProjectClip {
  // Motion file. In memory: absolute after load_project() (any path works:
  // relative ones are taken from the current folder). In the file: relative
  // to the project file's folder when it can be.
  std::string path;
  // Import settings (ImportOptions): nullopt = detected / from the file.
  std::optional<double> scale;
  std::optional<double> source_fps;
  std::string asf;  // skeleton for an AMC clip; empty finds it beside the AMC
  // Written absolute in the file (kept so by every save), else relative.
  bool path_absolute = false;
  bool asf_absolute = false;
  // Frames at the working rate, as built (positive in a saved project).
  // import_project_clips() checks the file still gives this many (0 = not
  // built yet: not checked).
  int frames = 0;
  // The root-translation scale of the clip's mapping onto the character
  // skeleton (map_onto_character), as built; import_project_clips() checks
  // the clip still maps with it (0 = not recorded: not checked).
  double root_scale = 0.0;
  // The mirror image of the file's motion (io/mirror.h), as `build --mirror`
  // adds one for every file; named clip_name() = the stem and "~m".
  bool mirrored = false;
  // The take of a scene file of several ("take" in the file; empty: the
  // file's only take, or not a scene file).
  std::string take = {};
};

// A rest pose for retargeting: a frame of a motion file (at the file's own
// rate), "FILE:FRAME" on the command line.
struct RestPoseRef {
  std::string path;  // absolute in memory, as ProjectClip::path
  std::string take;  // of a scene file of several; empty otherwise
  int frame = 0;
  bool path_absolute = false;
};

// "FILE:FRAME" (FILE may be "FILE:TAKE") to a rest pose; the error names the
// text. The path is made absolute.
Result<RestPoseRef> parse_rest_pose(const std::string& text);

// The clip's name in frame references, pictures and the asset: the file's
// stem, then ":TAKE" for a take of a scene file of several, and "~m" for a
// mirrored clip.
std::string clip_name(const ProjectClip& clip);

// Bounds of a recorded root scale (a performer 1000 times the character's
// size is a wrong file, not a performer).
inline constexpr double kMinRootScale = 1e-3;
inline constexpr double kMaxRootScale = 1e3;

struct Project {
  std::vector<ProjectClip> clips;
  // The character skeleton every clip is mapped onto for the metric and
  // for playing (io/character_mapping.h): a skeleton file (BVH or ASF;
  // absolute in memory, relative in the file like clip paths), or empty
  // for the first clip's skeleton from its body root down.
  std::string skeleton;
  bool skeleton_absolute = false;
  std::optional<double> skeleton_scale;  // metres per unit of that file; nullopt = its own
  // Clip joint names to the character's (io/joint_map.h), as given.
  JointMap joint_map;
  // Frames that are the rest pose of their rig (io/rest_pose.h): each sets
  // the rest of the character skeleton and of every clip on the same rig, in
  // place of the rest its file states ("rest_poses" under "character").
  std::vector<RestPoseRef> rest_poses;
  // Pose metric (PoseFeatureOptions) at the working rate.
  double fps = 30.0;                  // working rate every clip is resampled to
  std::optional<int> window;          // pose window in frames; unset = round(fps / 3)
  std::vector<double> joint_weights;  // one per joint; empty = default_joint_weights()
  std::optional<double> height;       // metres distances are divided by; unset = measured
  // Graph settings (GraphBuildOptions): the values actually used.
  double pose_threshold = kDefaultPoseThreshold;
  double edge_threshold = kDefaultEdgeThreshold;
  int hubs = 0;                    // automatic hubs asked for; 0 = as many as qualify
  std::optional<int> min_matches;  // unset: the builder's rule (GraphBuildOptions)
  double min_gap_s = kDefaultMinGapSeconds;
  // Every automatic hub with its mirror image (BuildRequest::mirror_hubs);
  // needs mirrored clips.
  bool mirror_hubs = false;
  // Hubs match only frames whose feet touch the floor as the base's do
  // (GraphBuildOptions::match_contacts); "match_contacts" under "build",
  // absent (false) in files written before it.
  bool match_contacts = false;
  // The authored graph (global frames). Its pose_threshold / edge_threshold
  // mirror the fields above after load_project().
  FatGraph graph;
  // Parameterization settings (checked by validate_project through
  // validate_parameter_settings); the default is the file's {}.
  ParameterSettings parameterization;
};

// Writes the project atomically (write_file_atomically: through symlinks,
// keeping the file's mode), clip and skeleton paths relative to the folder
// of the real file at `path` unless marked absolute. Validates first
// (validate_project); on any failure the old file is left untouched. With
// `unchanged_since` (from load_project), refuses to replace a file another
// process saved after that load.
Status save_project(const std::string& path, const Project& project,
                    const FileStamp* unchanged_since = nullptr);

// Reads and validates a project: JSON syntax (with the line of the error),
// "format", "version" (newer than kProjectVersion is refused), every field's
// presence and type, unknown keys, that each clip file exists (relative
// paths from the project's folder), and everything validate_project checks.
// Errors name the file and, in the message, the field ("graph.edges[3].from").
// Only regular files up to 256 MB; JSON nested at most 64 deep, without
// duplicate keys. Relative paths are taken from the folder of the real file
// (symlinks resolved). `stamp`, when given, receives the identity of the
// file read (for save_project).
Result<Project> load_project(const std::string& path, FileStamp* stamp = nullptr);

// The consistency checks of load_project() on an in-memory project (no file
// access): clip frames positive; settings finite and in range (thresholds
// positive); every frame inside its clip; hub matches sorted, unique, holding
// the base and the added frames and none of the removed ones; edges inside
// one clip with first < end - 1, hub indices in range and ends among the
// matches of their hubs; fat edges with hubs in range, member edges in
// range, joining the fat edge's hubs, and no edge in two fat edges (or twice
// in one); assignments inside their clips. `file` names the errors.
Status validate_project(const Project& project, const std::string& file);

// The import options of one clip at the project's working rate.
ImportOptions clip_import_options(const Project& project, const ProjectClip& clip);

// One clip imported with its settings, mirrored when it is a mirrored clip
// (io/mirror.h; a rig that cannot be mirrored is an error naming the file).
// On its own skeleton: not yet mapped onto the character.
Result<Motion> import_project_clip(const Project& project, const ProjectClip& clip);

// Imports every clip with its settings at the project's rate, maps them onto
// the character skeleton (map_project_clips) and checks that each still has
// the stored frame count and root scale (an error, naming the file, when the
// source changed since the build). `progress` gets the fraction of clips done.
Result<std::vector<Motion>> import_project_clips(const Project& project,
                                                 const std::function<void(double)>& progress = {});

// The character skeleton of the project: the skeleton file's, or that of
// the project's first clip as imported (`first_clip`).
Result<Skeleton> project_character_skeleton(const Project& project, const Motion& first_clip);

// Maps imported clips (in project order) onto the project's character
// skeleton in place, with its joint map; one report per clip. Errors name
// the clip (or the joint map entry naming no character joint).
Result<std::vector<MappingReport>> map_project_clips(const Project& project,
                                                     std::vector<Motion>& clips);

// Pose features of imported clips with the project's metric settings.
PoseFeatureOptions feature_options(const Project& project);
Result<PoseFeatures> build_project_features(const Project& project,
                                            const std::vector<Motion>& clips);

// Per clip, the clip holding its mirror image (the same file and take, the
// other `mirrored`), or -1 (GraphBuildOptions::mirror_clip); empty when no
// clip has one.
std::vector<int> mirror_clips(const Project& project);

// GraphBuildOptions from the project's settings; base_frames are the bases of
// the hubs the user chose (Hub::user_base), in hub order; mirror_clip from
// mirror_clips() when the project asks for mirror_hubs.
GraphBuildOptions graph_build_options(const Project& project);

// min_gap_s in frames at the working rate (at least 1).
int min_gap_frames(const Project& project);

}  // namespace fg
