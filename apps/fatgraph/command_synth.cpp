// `fatgraph synth NAME.fg -o OUT.bvh|OUT.glb|OUT.gltf`: a character plays the
// asset (driven by a script or by random weights) and the result is written
// as BVH or glTF, by the output's extension.
// `fatgraph evaluate OUT.bvh --against SOURCE...`: quality measures of it.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "command_runtime.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/root_bone.h"
#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::cli {

namespace {

// The first frame that a BVH file cannot hold as our reader reads it (a
// value that is not finite, or a position beyond the reader's 1e9), or -1.
// glTF output is held to the same bound.
// The asset's bounds should make this impossible; this last check keeps a
// damaged asset from being written as a success (issue 20).
int first_unwritable_frame(const Motion& m) {
  constexpr float kMaxWritten = 1e9f;  // bvh_reader.cpp's kMaxMagnitude
  for (int f = 0; f < m.frame_count; ++f) {
    for (const Quat& q : m.frame_rotations(f))
      if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        return f;
    for (const Vec3& t : m.frame_translations(f))
      if (!(std::fabs(t.x) <= kMaxWritten && std::fabs(t.y) <= kMaxWritten &&
            std::fabs(t.z) <= kMaxWritten))
        return f;
  }
  return -1;
}

nlohmann::json quality_json(const MotionQuality& q) {
  return {{"frames", q.frames},
          {"seconds", q.seconds},
          {"height_m", q.height},
          {"nan_values", q.nan_values},
          {"foot_joints", {q.foot_joints[0], q.foot_joints[1]}},
          {"contact_fraction", q.contact_fraction},
          {"foot_skating", q.foot_skating},
          {"max_rotation_step_rad", q.max_rotation_step},
          {"p99_rotation_step_rad", q.p99_rotation_step},
          {"max_angular_acceleration", q.max_angular_acceleration},
          {"p99_angular_acceleration", q.p99_angular_acceleration},
          {"root_speed_mean", q.root_speed_mean},
          {"root_speed_max", q.root_speed_max}};
}

}  // namespace

Command add_synth_command(CLI::App& root) {
  struct Args {
    std::string asset, script, output;
    double seconds = 10.0;
    std::uint64_t seed = 1;
    float halflife = rt::CharacterOptions{}.inertialization_halflife;
    float offset_acceleration = rt::CharacterOptions{}.inertialization_acceleration;
    bool json = false;
    bool no_foot_locking = false;
    bool no_foot_anchor = false;
    bool no_offset_step_bound = false;
    bool no_look_ahead = false;
    std::string root_bone;
    bool skin = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("synth", "Play a compiled asset and write the motion as BVH or glTF");
  app->add_option("asset", args->asset, "Compiled asset (.fg)")->required();
  app->add_option("-o,--output", args->output,
                  "File to write: .bvh, .fbx, or .gltf / .glb (glTF 2.0)")
      ->required();
  app->add_flag("--skin", args->skin,
                "glTF only: add a skinned figure (a prism per bone) so any viewer shows a body");
  app->add_option("--seconds", args->seconds, "Length (default 10)")
      ->check(number_in(0.001, 86400.0, "a length in seconds"));
  app->add_option("--script", args->script, "Event script (see docs/runtime.md)");
  app->add_option("--seed", args->seed, "Seed of the random weights (default 1)")
      ->check(seed_number());
  app->add_option("--halflife", args->halflife,
                  "Inertialization half-life in seconds at hubs (default 0.07; 0 = off)")
      ->check(number_in(0.0, 10.0, "a half-life in seconds"));
  app->add_option("--offset-acceleration", args->offset_acceleration,
                  "How hard a hub's offset may start to turn a joint, in multiples of the asset's "
                  "p99 angular acceleration; past it the joint's half-life grows, up to 4x "
                  "(default 1.5; 0 = one half-life for every joint)")
      ->check(number_in(0.0, 1000.0, "a multiple of the asset's p99 angular acceleration"));
  app->add_flag("--no-foot-locking", args->no_foot_locking,
                "Leave the blend's feet as they are (planted feet are locked by default)");
  app->add_flag("--no-foot-anchor", args->no_foot_anchor,
                "Let the root follow the blend alone at hubs (by default it moves so that a foot "
                "planted in both blends stays put while the hub's offset decays)");
  app->add_flag("--no-offset-step-bound", args->no_offset_step_bound,
                "Let a hub's decaying offsets add to a joint's turn past the members' fastest "
                "(CharacterOptions::offset_steps_within_members off), to compare");
  app->add_flag("--no-look-ahead", args->no_look_ahead,
                "Aim each scripted target alone (by default a target is aimed knowing the next, "
                "so that a path of targets keeps its heading)");
  app->add_option("--root-bone", args->root_bone,
                  "Write the path and heading onto a root bone of this name on the floor, the "
                  "hips below it (root motion as engines take it)");
  app->add_flag("--json", args->json, "Print the played segments as JSON");
  return {
      app, [args]() -> int {
        if (int refused =
                refuse_output_over_inputs("-o", args->output, {args->asset, args->script}))
          return refused;
        auto output = motion_output(args->output, args->skin, "");
        if (!output) return fail(output.error());
        auto asset = rt::load_asset(args->asset);
        if (!asset) return fail(asset.error());
        std::vector<ScriptEvent> events;
        if (!args->script.empty()) {
          auto text = read_regular_file(args->script, 64u << 20);
          if (!text) return fail(text.error());
          auto parsed = parse_script(*text, args->script);
          if (!parsed) return fail(parsed.error());
          events = std::move(*parsed);
        }
        SynthesisOptions o;
        o.seconds = args->seconds;
        o.seed = args->seed;
        o.character.inertialization_halflife = args->halflife;
        o.character.inertialization_acceleration = args->offset_acceleration;
        o.character.foot_locking = !args->no_foot_locking;
        o.character.anchor_feet_at_hubs = !args->no_foot_anchor;
        o.character.offset_steps_within_members = !args->no_offset_step_bound;
        o.look_ahead = !args->no_look_ahead;
        auto s = synthesize(*asset, events, o, args->script);
        if (!s) return fail(s.error());
        if (const int bad = first_unwritable_frame(s->motion); bad >= 0)
          return fail(args->asset +
                      ": the motion played from it is not finite or leaves the "
                      "range a motion file holds at frame " +
                      std::to_string(bad) + " (of " + std::to_string(s->motion.frame_count) +
                      "); nothing written to " + args->output);
        if (!args->root_bone.empty()) {
          auto rooted = with_root_bone(s->motion, args->root_bone, s->headings, "--root-bone");
          if (!rooted) return fail(rooted.error());
          s->motion = std::move(*rooted);
        }
        if (Status saved = save_motion(*output, s->motion); !saved) return fail(saved.error());
        if (args->json) {
          nlohmann::json j;
          j["output"] = args->output;
          j["frames"] = s->motion.frame_count;
          j["fps"] = asset->fps();
          j["nan_frames"] = s->nan_frames;
          // Smoothness at the hubs against the clip's own distribution.
          const AngularProfile profile = angular_profile(s->motion);
          std::vector<int> hub_frames;
          for (std::size_t k = 1; k < s->edges.size(); ++k)
            hub_frames.push_back(static_cast<int>(std::lround(s->edges[k].start * asset->fps())));
          const NearFrames near = largest_near(profile, hub_frames, 2);
          j["transitions"] = {
              {"count", hub_frames.size()},
              {"max_angular_speed", near.max_speed},
              {"max_angular_acceleration", near.max_acceleration},
              {"clip_p99_angular_speed", quantile(profile.speed, 0.99)},
              {"clip_p99_angular_acceleration", quantile(profile.acceleration, 0.99)},
              {"clip_max_angular_acceleration", quantile(profile.acceleration, 1.0)}};
          j["segments"] = nlohmann::json::array();
          for (std::size_t k = 0; k < s->edges.size(); ++k) {
            const PlayedEdge& e = s->edges[k];
            // The last segment is cut off by the end of the motion.
            const bool complete = k + 1 < s->edges.size();
            const double end = complete ? s->edges[k + 1].start
                                        : (s->motion.frame_count - 1) * s->motion.frame_time;
            nlohmann::json seg = {
                {"start", e.start},
                {"duration", end - e.start},
                {"complete", complete},
                {"shortest_member_s", e.shortest_member_s},
                {"longest_member_s", e.longest_member_s},
                {"fat_edge", e.fat_edge},
                {"name", asset->fat_edges()[static_cast<std::size_t>(e.fat_edge)].name},
                {"nonzero_weights", e.nonzero_weights}};
            if (e.joint >= 0) {
              seg["parameter_joint"] = asset->skeleton().names[static_cast<std::size_t>(e.joint)];
              seg["parameter_time"] = e.time;
            }
            if (e.has_target) seg["target"] = {e.target.x, e.target.y, e.target.z};
            if (e.has_expected) seg["expected"] = {e.expected.x, e.expected.y, e.expected.z};
            j["segments"].push_back(std::move(seg));
          }
          print_json(j);
        } else {
          std::cout << args->output << ": " << s->motion.frame_count << " frames, "
                    << s->edges.size() << " segments played\n";
        }
        return 0;
      }};
}

Command add_evaluate_command(CLI::App& root) {
  struct Args {
    std::string file;
    std::vector<std::string> against;
    ImportArgs import;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "evaluate", "Foot skating, smoothness and root speed of a clip, beside its sources");
  app->add_option("file", args->file, "Motion to measure (e.g. from synth)")->required();
  app->add_option("--against", args->against, "Source clips to measure the same way");
  add_import_options(*app, args->import);
  app->add_flag("--json", args->json, "Print JSON");
  return {
      app, [args]() -> int {
        auto m = load(args->file, args->import);
        if (!m) return fail(m.error());
        ImportArgs source_import = args->import;
        if (source_import.fps <= 0.0) source_import.fps = m->motion.fps();
        const MotionQuality q = measure_quality(m->motion);
        nlohmann::json j;
        j["file"] = args->file;
        j["synthesized"] = quality_json(q);
        j["sources"] = nlohmann::json::array();
        MotionQuality worst_source;
        double skate_weighted = 0.0, contact_frames = 0.0;
        for (const std::string& src : args->against) {
          auto s = load(src, source_import);
          if (!s) return fail(s.error());
          const MotionQuality sq = measure_quality(s->motion);
          nlohmann::json sj = quality_json(sq);
          sj["file"] = src;
          j["sources"].push_back(sj);
          worst_source.max_rotation_step =
              std::max(worst_source.max_rotation_step, sq.max_rotation_step);
          worst_source.max_angular_acceleration =
              std::max(worst_source.max_angular_acceleration, sq.max_angular_acceleration);
          const double cf = sq.contact_fraction * sq.frames;
          skate_weighted += sq.foot_skating * cf;
          contact_frames += cf;
        }
        if (!args->against.empty()) {
          const double source_skate = contact_frames > 0.0 ? skate_weighted / contact_frames : 0.0;
          j["comparison"] = {
              {"source_foot_skating", source_skate},
              {"foot_skating_ratio", source_skate > 0.0 ? q.foot_skating / source_skate : 0.0},
              {"source_max_rotation_step_rad", worst_source.max_rotation_step},
              {"rotation_step_ratio", worst_source.max_rotation_step > 0.0
                                          ? q.max_rotation_step / worst_source.max_rotation_step
                                          : 0.0},
              {"source_max_angular_acceleration", worst_source.max_angular_acceleration}};
        }
        if (args->json) {
          print_json(j);
          return 0;
        }
        auto line = [](const std::string& name, const MotionQuality& x) {
          std::cout << name << ": " << x.frames << " frames, NaN " << x.nan_values
                    << ", foot skating " << x.foot_skating << " heights/s (contact "
                    << x.contact_fraction * 100.0 << "%), max rotation step " << x.max_rotation_step
                    << " rad, max angular acceleration " << x.max_angular_acceleration
                    << " rad/s^2, root speed mean " << x.root_speed_mean << " m/s\n";
        };
        line(args->file, q);
        for (std::size_t i = 0; i < args->against.size(); ++i) {
          MotionQuality sq;
          const auto& sj = j["sources"][i];
          sq.frames = sj["frames"];
          sq.nan_values = sj["nan_values"];
          sq.foot_skating = sj["foot_skating"];
          sq.contact_fraction = sj["contact_fraction"];
          sq.max_rotation_step = sj["max_rotation_step_rad"];
          sq.max_angular_acceleration = sj["max_angular_acceleration"];
          sq.root_speed_mean = sj["root_speed_mean"];
          line(args->against[i], sq);
        }
        if (j.contains("comparison"))
          std::cout << "foot skating ratio " << j["comparison"]["foot_skating_ratio"]
                    << ", rotation step ratio " << j["comparison"]["rotation_step_ratio"] << "\n";
        return 0;
      }};
}

}  // namespace fg::cli
