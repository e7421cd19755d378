// Uses the four libraries of an installed fatgraph: forward kinematics of a
// hand-built arm (core), a synthetic walk written as BVH and read back (io),
// the pose distance matrix of that walk (offline), and a character walking on
// a walk compiled into a run-time asset (offline's compiler, runtime).
// `fatgraph_consumer [ASSET.fg]` also saves that asset, for the runtime-only
// consumer. Prints the version and exits 0 when every check holds.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/core/version.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/character.h"

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what);
    ++failures;
  }
}

bool near(fg::Vec3 a, fg::Vec3 b) { return fg::length(a - b) < 1e-5f; }

}  // namespace

int main(int argc, char** argv) {
  check(std::strcmp(FG_VERSION_STRING, FATGRAPH_PACKAGE_VERSION) == 0,
        "version.h agrees with the package version");

  // Shoulder at (0, 1.5, 0), upper arm 0.3 m and forearm 0.25 m along +X;
  // the shoulder turned 90 degrees about +Z and the elbow -90 degrees.
  fg::Skeleton arm;
  arm.add_joint("Shoulder", -1, {0.0f, 0.0f, 0.0f}, fg::RotationOrder::kZYX, true);
  arm.add_joint("Elbow", 0, {0.3f, 0.0f, 0.0f});
  arm.add_joint("Wrist", 1, {0.25f, 0.0f, 0.0f});
  check(fg::validate_skeleton(arm).ok(), "valid skeleton");
  const float quarter = 1.5707963f;
  const std::vector<fg::Quat> rotations{fg::quat_from_axis_angle({0, 0, 1}, quarter),
                                        fg::quat_from_axis_angle({0, 0, 1}, -quarter),
                                        fg::quat_identity()};
  const std::vector<fg::Vec3> translations{{0.0f, 1.5f, 0.0f}, arm.offsets[1], arm.offsets[2]};
  std::vector<fg::Transform> globals(3);
  fg::forward_kinematics(arm, rotations, translations, globals);
  check(near(globals[1].translation, {0.0f, 1.8f, 0.0f}), "elbow above the shoulder");
  check(near(globals[2].translation, {0.25f, 1.8f, 0.0f}), "wrist beside the elbow");

  // Offline: a 4-step synthetic walk, its pose features and distance matrix.
  fg::SyntheticWalkOptions walk_options;
  walk_options.steps = 4;
  auto walk = fg::generate_synthetic_walk(walk_options);
  check(walk.ok(), "synthetic walk");
  if (!walk.ok()) return 1;
  std::ostringstream bvh;
  fg::write_bvh(bvh, walk->motion);
  auto reread = fg::parse_bvh(bvh.str(), "walk.bvh");
  check(reread.ok() && reread->frame_count == walk->motion.frame_count &&
            reread->skeleton.joint_count() == walk->motion.skeleton.joint_count(),
        "the walk written as BVH reads back");
  const fg::Motion* clips[] = {&walk->motion};
  auto features = fg::PoseFeatures::build(clips);
  check(features.ok(), "pose features");
  if (!features.ok()) return 1;
  const int n = walk->motion.frame_count;
  fg::DistanceRunOptions run;
  run.threads = 2;
  auto d = fg::distance_matrix(*features, run);
  check(d.ok() && d->size() == static_cast<std::size_t>(n) * static_cast<std::size_t>(n),
        "distance matrix size");
  if (!d.ok()) return 1;
  double diagonal = 0.0, asymmetry = 0.0, largest = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double v = (*d)[static_cast<std::size_t>(i * n + j)];
      if (i == j) diagonal = std::fmax(diagonal, std::fabs(v));
      asymmetry = std::fmax(asymmetry, std::fabs(v - (*d)[static_cast<std::size_t>(j * n + i)]));
      largest = std::fmax(largest, v);
    }
  check(diagonal < 1e-3, "zero diagonal");
  check(asymmetry < 1e-3, "symmetric");
  check(largest > 0.01, "distinct poses apart");

  // Runtime: author and compile a 16-step walk, then let a character walk 3 s.
  walk_options.steps = 16;
  auto long_walk = fg::generate_synthetic_walk(walk_options);
  check(long_walk.ok(), "16-step walk");
  if (!long_walk.ok()) return 1;
  const fg::Motion* long_clips[] = {&long_walk->motion};
  auto long_features = fg::PoseFeatures::build(long_clips);
  check(long_features.ok(), "features of the 16-step walk");
  if (!long_features.ok()) return 1;
  auto graph = fg::build_fat_graph(*long_features, {});
  check(graph.ok(), "fat graph");
  if (!graph.ok()) return 1;
  fg::Project project;
  project.clips.push_back({.path = "walk.bvh", .frames = long_walk->motion.frame_count});
  project.graph = *graph;
  auto asset = fg::compile_project(project, {long_walk->motion}, *long_features);
  check(asset.ok(), "compiled asset");
  if (!asset.ok()) return 1;
  if (argc > 1) check(fg::rt::save_asset(argv[1], *asset).ok(), "asset saved");
  auto character = fg::rt::Character::create(*asset);
  check(character.ok(), "character");
  if (!character.ok()) return 1;
  for (int f = 0; f < 90; ++f) character->update(1.0f / 30.0f);
  const fg::Vec3 root = character->root().translation;
  const double walked = std::hypot(static_cast<double>(root.x), static_cast<double>(root.z));
  check(walked > 1.5, "the character walked more than 1.5 m in 3 s");

  std::printf(
      "fatgraph %s: wrist at (%.3f, %.3f, %.3f), %d frames, largest distance %.4f, walked %.2f m\n",
      FG_VERSION_STRING, static_cast<double>(globals[2].translation.x),
      static_cast<double>(globals[2].translation.y), static_cast<double>(globals[2].translation.z),
      n, largest, walked);
  return failures == 0 ? 0 : 1;
}
