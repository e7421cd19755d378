// Compiled assets for the run-time tests, made from data whose answer is
// known: the synthetic walk (always available) and real capture (may be
// absent; callers skip).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "fatgraph/io/import.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/project_edit.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset.h"

namespace fg::test {

struct CompiledCorpus {
  std::vector<Motion> clips;
  Project project;
  rt::Asset asset;
  CompileReport report;
};

// A hand edit of the built project (offline/project_edit.h) made before it
// is compiled, as the viewer's author mode makes them.
using ProjectEdit = std::function<void(Project&, const PoseFeatures&)>;

// Builds the graph of `clips` with default settings and compiles it.
inline CompiledCorpus compile_clips(std::vector<Motion> clips, std::vector<std::string> names,
                                    const GraphBuildOptions& graph_options = {},
                                    const ProjectEdit& edit = {}) {
  CompiledCorpus c;
  c.clips = std::move(clips);
  std::vector<const Motion*> pointers;
  for (const Motion& m : c.clips) pointers.push_back(&m);
  auto features = PoseFeatures::build(pointers);
  EXPECT_TRUE(features) << features.error().to_string();
  auto graph = build_fat_graph(*features, graph_options);
  EXPECT_TRUE(graph) << graph.error().to_string();
  for (std::size_t i = 0; i < c.clips.size(); ++i) {
    ProjectClip pc;
    pc.path = names[i];
    pc.frames = c.clips[i].frame_count;
    c.project.clips.push_back(pc);
  }
  c.project.fps = c.clips[0].fps();
  c.project.graph = *graph;
  c.project.pose_threshold = graph->pose_threshold;
  c.project.edge_threshold = graph->edge_threshold;
  if (edit) edit(c.project, *features);
  auto asset = compile_project(c.project, c.clips, *features, {}, &c.report);
  EXPECT_TRUE(asset) << asset.error().to_string();
  if (asset) c.asset = std::move(*asset);
  return c;
}

// Four synthetic walks of 20 steps at 30 fps: one hub, one fat edge.
// `edit` changes the built project before it is compiled.
inline CompiledCorpus synthetic_walk_asset(const ProjectEdit& edit = {}) {
  std::vector<Motion> clips;
  std::vector<std::string> names;
  for (int seed = 11; seed < 15; ++seed) {
    SyntheticWalkOptions o;
    o.steps = 20;
    o.seed = static_cast<std::uint64_t>(seed);
    auto w = generate_synthetic_walk(o);
    EXPECT_TRUE(w) << w.error().to_string();
    clips.push_back(w->motion);
    names.push_back("walk_" + std::to_string(seed) + ".bvh");
  }
  return compile_clips(std::move(clips), std::move(names), {}, edit);
}

// The same walks with a second hub half a gait cycle from the first: every
// cycle is cut in two, so the graph has two hubs and fat edges from each to
// the other (and whatever short pieces the takes' ends leave).
inline CompiledCorpus two_hub_walk_asset() {
  return synthetic_walk_asset([](Project& project, const PoseFeatures& features) {
    const Hub& first = project.graph.hubs.at(0);
    ASSERT_GE(first.matches.size(), 3u);
    const int between = (first.matches[1] + first.matches[2]) / 2;
    auto added = add_hub(project, features, between);
    ASSERT_TRUE(added) << added.error().to_string();
  });
}

}  // namespace fg::test
