// The cost of the run time's per-frame update, measured against a same-run
// baseline, shared by `bench runtime` and `bench quality`.
#pragma once

#include "fatgraph/core/error.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/character.h"

namespace fg::cli {

struct CrowdRun {
  double seconds = 0.0;  // wall time of the timed updates
  long char_frames = 0;
  double mean_weights = 0.0;  // non-zero weights per character at the end
};

// `characters` characters on `threads` threads play `seconds` of simulated
// time with every fat edge's weights set to `weights` non-zero members
// (0 = all), seeded; the full update (blend, time warp, root motion, hub
// transitions, forward kinematics) is timed. `options` are every
// character's (their start placement is spread out).
Result<CrowdRun> run_crowd(const rt::Asset& asset, int characters, int threads, double seconds,
                           int weights, const rt::CharacterOptions& options = {});

// Baseline, seconds for the same character-frames: per character-frame,
// copy one stored frame's rotations and run forward kinematics on them
// (playing a single clip without blending).
double run_copy_fk_baseline(const rt::Asset& asset, int characters, double seconds);

}  // namespace fg::cli
