// A folder of ../shared/mocap built and compiled as `fatgraph build` and
// `fatgraph compile` do, for the tests that play real corpora.
#pragma once

#include <string>
#include <utility>

#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/build.h"
#include "fatgraph/offline/compile.h"
#include "test_paths.h"

namespace fg::test {

struct CompiledFolder {
  BuiltProject built;
  rt::Asset asset;
};

// At 30 fps, with the request's other settings.
inline Result<CompiledFolder> build_folder(const std::string& folder, BuildRequest request = {}) {
  request.files = expand_motion_inputs({mocap_dir() + "/" + folder});
  request.import.fps = 30.0;
  auto built = build_project(request);
  if (!built) return built.error();
  auto asset = compile_project(built->project, built->clips, built->features);
  if (!asset) return asset.error();
  return CompiledFolder{std::move(*built), std::move(*asset)};
}

// The HDM05 sneaking as bench/quality_corpora.txt builds it (pose
// threshold 0.11, so that every take is in its loop).
inline Result<CompiledFolder> build_sneaking() {
  BuildRequest request;
  request.pose_threshold = 0.11;
  return build_folder("sneak/hdm05", request);
}

}  // namespace fg::test
