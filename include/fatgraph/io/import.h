// One entry point for every motion file: picks the reader by extension
// (.bvh, .amc; .fbx, .gltf, .glb, .dae through scene_reader.h), converts to
// metres, and optionally resamples. This is what
// every CLI command and test uses, so all of them share the same options.
#pragma once

#include <optional>
#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/io/up_axis.h"

namespace fg {

// Limits of import: metres per file unit, and what resampling may produce
// (frames, and frames times joints: about 1 GB of poses).
inline constexpr double kMinImportScale = 1e-6;
inline constexpr double kMaxImportScale = 1e6;
// Most frames per second a rate option may ask for (ImportOptions::fps,
// source_fps).
inline constexpr double kMaxImportFps = 10000.0;
inline constexpr int kMaxResampledFrames = 1'000'000;  // over 9 hours at 30 fps
inline constexpr double kMaxResampledSamples = 32.0 * 1024 * 1024;

struct ImportOptions {
  // Metres per file unit; nullopt detects it (see body_scale.h).
  // [Units] metres per unit. [Limit] kMinImportScale..kMaxImportScale.
  std::optional<double> scale;
  // Resample to this rate; nullopt keeps the file's rate.
  // [Units] frames per second. [Limit] (0, kMaxImportFps].
  std::optional<double> fps;
  // The file's own rate when the file does not say it (BVH "Frame Time: 0",
  // AMC). For BVH, `fps` is used as the source rate when this is not given.
  // [Units] frames per second. [Limit] (0, kMaxImportFps].
  std::optional<double> source_fps;
  // Skeleton for an AMC file; empty finds it with find_asf_for_amc().
  std::string asf_path;
  // The take of a scene file (scene_reader.h) that holds several; empty
  // takes it from a "FILE:TAKE" path (split_motion_input(), motion_files.h),
  // else the file's only take.
  std::string take = {};
  // The file's up axis. kZ turns the clip to Y-up (convert_z_up_to_y_up(),
  // up_axis.h) right after reading, before the unit and height are measured.
  UpAxis up = UpAxis::kY;
};

struct ImportedMotion {
  Motion motion;              // metres, Y up, at the requested rate
  std::string format;         // "bvh", "asf/amc", "fbx", "gltf" or "collada"
  std::string take;           // the take read, for a scene file
  std::string skeleton_path;  // the ASF used, for AMC input
  double scale = 1.0;         // metres per file unit that was applied
  bool scale_detected = false;
  double height_m = 0.0;  // measured standing height after scaling
  double source_fps = 0.0;
  int source_frames = 0;
};

Result<ImportedMotion> import_motion(const std::string& path, const ImportOptions& options = {});

}  // namespace fg
