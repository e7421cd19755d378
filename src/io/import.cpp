#include "fatgraph/io/import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/frame_count.h"
#include "fatgraph/io/asf_amc_reader.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/motion_files.h"
#include "fatgraph/io/scene_reader.h"
#include "fatgraph/io/resample.h"

namespace fg {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool valid_rate(double fps) { return std::isfinite(fps) && fps > 0.0 && fps <= kMaxImportFps; }

}  // namespace

Result<ImportedMotion> import_motion(const std::string& input, const ImportOptions& options) {
  // "FILE:TAKE" names one take of a scene file; the file is what is read.
  const MotionInput in =
      options.take.empty() ? split_motion_input(input) : MotionInput{input, options.take};
  const std::string& path = in.file;
  if (options.fps && !valid_rate(*options.fps))
    return Error{path, 0, "the rate to resample to must be in (0, 10000] fps",
                 ErrorCode::kInvalidArgument, "fps"};
  if (options.source_fps && !valid_rate(*options.source_fps))
    return Error{path, 0, "the source frame rate must be in (0, 10000]",
                 ErrorCode::kInvalidArgument, "source_fps"};
  if (options.scale && !(*options.scale >= kMinImportScale && *options.scale <= kMaxImportScale))
    return Error{path, 0, "the scale must be between 1e-6 and 1e6 metres per file unit (or 'auto')",
                 ErrorCode::kInvalidArgument, "scale"};

  ImportedMotion out;
  double unit_hint = 0.0;  // metres per unit the file itself states, if any
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    BvhReadOptions bvh;
    bvh.fps_if_unknown = options.source_fps.value_or(options.fps.value_or(0.0));
    auto read = read_bvh(path, bvh);
    if (!read) return read.error();
    out.motion = std::move(read).value();
    out.format = "bvh";
  } else if (ext == ".amc") {
    std::string asf = options.asf_path;
    if (asf.empty()) asf = find_asf_for_amc(path);
    if (asf.empty())
      return Error{path, 0,
                   "no skeleton for this AMC file: found no matching .asf beside it; give the "
                   "skeleton's file",
                   ErrorCode::kNotFound, "asf"};
    AsfAmcReadOptions amc;
    amc.fps = options.source_fps.value_or(0.0);
    auto read = read_asf_amc(asf, path, amc);
    if (!read) return read.error();
    out.motion = std::move(read->motion);
    unit_hint = read->length_unit_m;
    out.format = "asf/amc";
    out.skeleton_path = asf;
  } else if (has_scene_extension(path)) {
    SceneReadOptions scene;
    scene.take = in.take;
    scene.fps = options.source_fps;
    scene.fps_if_unknown = options.fps;
    auto read = read_scene_motion(path, scene);
    if (!read) return read.error();
    out.motion = std::move(read->motion);
    unit_hint = read->metres_per_unit;
    out.format = read->format;
    out.take = read->take;
  } else if (ext == ".asf") {
    return Error{path, 0,
                 "an ASF file holds only a skeleton: give the .amc motion (and this file as its "
                 "skeleton if it is not beside it)",
                 ErrorCode::kInvalidArgument, "asf"};
  } else {
    return Error{path, 0, "unknown motion file type '" + ext +
                                  "': expected .bvh, .amc, .fbx, .gltf, .glb or .dae"};
  }
  if (options.up == UpAxis::kZ) convert_z_up_to_y_up(out.motion);
  out.source_fps = out.motion.fps();
  out.source_frames = out.motion.frame_count;

  if (options.scale) {
    out.scale = *options.scale;
  } else if (unit_hint > 0.0) {
    out.scale = unit_hint;
    out.scale_detected = true;
  } else {
    out.scale = detect_unit(measure_height(out.motion));
    out.scale_detected = true;
  }
  if (out.scale != 1.0) scale_motion(out.motion, out.scale);
  if (options.fps && std::fabs(*options.fps - out.motion.fps()) > 1e-9 * *options.fps) {
    // Bound what resampling allocates before it does: a long frame time
    // asked at a high rate would otherwise mean billions of frames.
    const double span = std::max(0, out.motion.frame_count - 1) * out.motion.frame_time;
    const double frames = frame_count_for(span, *options.fps);  // as resample counts them
    const double samples = frames * std::max(1, out.motion.joint_count());
    if (frames > kMaxResampledFrames || samples > kMaxResampledSamples)
      return Error{
          path, 0,
          "resampling " + std::to_string(out.motion.frame_count) + " frames of " +
              std::to_string(out.motion.frame_time) + " s to " + std::to_string(*options.fps) +
              " fps would give " + std::to_string(static_cast<long long>(frames)) +
              " frames, more than the limit of " + std::to_string(kMaxResampledFrames) + " (or " +
              std::to_string(kMaxResampledSamples) + " joint samples); use a lower rate"};
    out.motion = resample(out.motion, *options.fps);
  }
  out.height_m = measure_height(out.motion);
  out.motion.source = input;
  return out;
}

}  // namespace fg
