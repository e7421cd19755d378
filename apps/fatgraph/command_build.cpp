// `fatgraph build IN... -o NAME.fgproj`: hubs, edges and fat edges of a
// corpus (Shin & Oh, section 3).
#include "command_build.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "fatgraph/core/body_root.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/graph_parts.h"
#include "fatgraph/offline/pose_features.h"
#include "fatgraph/offline/project.h"

namespace fg::cli {

namespace {

// Per clip, how it was mapped onto the character skeleton.
// `files` as the user named them; a mirrored clip (after them) names its file's.
nlohmann::json mapping_summary(const std::vector<std::string>& files,
                               const std::vector<ProjectClip>& clips,
                               const std::vector<MappingReport>& mapping) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t c = 0; c < mapping.size(); ++c)
    out.push_back({{"clip", c},
                   {"name", clip_name(clips[c])},
                   {"path", files[c % files.size()]},
                   {"mirrored", clips[c].mirrored},
                   {"root_scale", mapping[c].root_scale},
                   {"identical", mapping[c].identical},
                   {"missing", mapping[c].missing},
                   {"dropped", mapping[c].dropped}});
  return out;
}

std::string name_list(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// One line per clip that is not on the character skeleton as it is.
void print_mapping(const std::vector<ProjectClip>& clips,
                   const std::vector<MappingReport>& mapping) {
  for (std::size_t c = 0; c < mapping.size(); ++c) {
    const MappingReport& m = mapping[c];
    if (m.identical) continue;
    std::cout << "  clip " << c << " (" << std::filesystem::path(clips[c].path).filename().string()
              << (clips[c].mirrored ? ", mirrored" : "") << "): root translation x "
              << m.root_scale;
    if (!m.missing.empty())
      std::cout << "; rest rotation for " << m.missing.size() << " (" << name_list(m.missing)
                << ")";
    if (!m.dropped.empty())
      std::cout << "; dropped " << m.dropped.size() << " (" << name_list(m.dropped) << ")";
    std::cout << "\n";
  }
}

}  // namespace

nlohmann::json graph_summary(const PoseFeatures& f, const FatGraph& g) {
  nlohmann::json j;
  j["frames"] = f.frame_count();
  j["clips"] = f.clip_count();
  j["pose_threshold"] = g.pose_threshold;
  j["edge_threshold"] = g.edge_threshold;
  auto ref = [&](int frame) {
    const int c = f.clip_of(frame);
    return nlohmann::json{{"clip", c}, {"frame", frame - f.clip_first(c)}, {"global", frame}};
  };
  j["hubs"] = nlohmann::json::array();
  for (const Hub& h : g.hubs)
    j["hubs"].push_back({{"base", ref(h.base)}, {"match_count", h.matches.size()}});
  j["edges"] = g.edges.size();
  j["fat_edges"] = nlohmann::json::array();
  for (const FatEdge& fe : g.fat_edges) {
    nlohmann::json e{
        {"from", fe.from}, {"to", fe.to}, {"members", fe.members.size()}, {"name", fe.name}};
    int shortest = 1 << 30, longest = 0;
    for (int m : fe.members) {
      // Frames, both hub frames counted, as `compile --json` reports them.
      const Edge& edge = g.edges[static_cast<std::size_t>(m)];
      const int len = edge.end - edge.first;
      shortest = std::min(shortest, len);
      longest = std::max(longest, len);
    }
    e["frames_min"] = shortest;
    e["frames_max"] = longest;
    j["fat_edges"].push_back(e);
  }
  j["connected_parts"] = nlohmann::json::array();
  for (const GraphPart& part : strongly_connected_parts(g, f.frame_count()))
    j["connected_parts"].push_back({{"hubs", part.hubs},
                                    {"fat_edges", part.fat_edges},
                                    {"segments", part.segments},
                                    {"share", part.share}});
  return j;
}

std::string connected_parts_text(const nlohmann::json& summary) {
  const auto& parts = summary["connected_parts"];
  std::string out = std::to_string(parts.size()) + " strongly connected part" +
                    (parts.size() == 1 ? "" : "s") +
                    (parts.size() > 1 ? " (a character stays in the one it starts in)" : "") + "\n";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    std::string hubs;
    for (const auto& h : parts[i]["hubs"]) hubs += (hubs.empty() ? "" : ", ") + h.dump();
    char share[32];
    std::snprintf(share, sizeof share, "%.0f%%", 100.0 * parts[i]["share"].get<double>());
    out += "  part " + std::to_string(i) + ": hubs " + hubs + "; " +
           std::to_string(parts[i]["fat_edges"].size()) + " fat edges, " +
           parts[i]["segments"].dump() + " segments, " + share + " of the motion\n";
  }
  return out;
}

Result<BuiltProject> run_build(const BuildArgs& args, StageReporter& reporter) {
  BuildRequest request;
  request.files = args.files;
  auto import = to_import_options(args.import);
  if (!import) return import.error();
  request.import = std::move(*import);
  request.window = args.window;
  request.pose_threshold = args.pose_threshold;
  request.edge_threshold = args.edge_threshold;
  request.hubs = args.hubs;
  request.min_matches = args.min_matches;
  request.min_gap_s = args.min_gap_s;
  request.pool = args.pool;
  request.bases = args.bases;
  const std::optional<BuildProfile> profile = parse_build_profile(args.profile);
  if (!profile) return Error{"", 0, "--profile " + args.profile + ": expected general or kicks"};
  request.profile = *profile;
  request.skeleton = args.skeleton;
  request.joint_map = args.joint_map;
  request.rest_poses = args.rest_poses;
  request.mirror = args.mirror;
  request.mirror_hubs = args.mirror_hubs;
  if (!args.match_contacts.empty()) request.match_contacts = args.match_contacts == "on";
  reporter.update(kStageLoad, 0.0, static_cast<double>(args.files.size()), "files");
  request.stage_progress = reporter.stages();
  auto built = build_project(request);
  reporter.finish();
  return built;
}

Command add_build_command(CLI::App& root) {
  struct Args : BuildArgs {
    std::string output;
    bool json = false, quiet = false;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  args->import.fps = 30.0;
  CLI::App* app = root.add_subcommand(
      "build", "Find hubs, edges and fat edges of a corpus and save the project");
  app->add_option("inputs", args->files,
                  "Motion files (.bvh, .amc, .fbx, .gltf, .glb, .dae; FILE:TAKE for one take) or "
                  "folders of them")
      ->required();
  app->add_option("-o,--output", args->output, "Project file to write (.fgproj)");
  add_import_options(*app, args->import);
  app->add_option("--window", args->window, "Pose window in frames (default: 1/3 s)")
      ->check(count_in(1, kMaxWindowFrames));
  app->add_option("--pose-threshold", args->pose_threshold,
                  "Match threshold on D (default " + decimal_text(kDefaultPoseThreshold) +
                      ", or the profile's)")
      ->check(positive_number(1e300, "a threshold"));
  app->add_option("--edge-threshold", args->edge_threshold,
                  "Fat-edge linkage threshold (default " + decimal_text(kDefaultEdgeThreshold) +
                      ", or the profile's)")
      ->check(positive_number(1e300, "a threshold"));
  app->add_option("--hubs", args->hubs,
                  "Automatic hubs to find (default: all with enough matches, at most " +
                      std::to_string(kMostHubsFound) + ")")
      ->check(count_in(0, kMaxAutomaticHubs));
  app->add_option("--min-matches", args->min_matches,
                  "Smallest match set worth a hub, for every hub (default " +
                      std::to_string(kDefaultMinMatches) +
                      ", and a later hub needs a fifth of the first's)")
      ->check(count_in(kMinMatchesLeast, kMaxMinMatches));
  app->add_option("--min-gap", args->min_gap_s,
                  "Seconds between matches of one hub (default " +
                      decimal_text(kDefaultMinGapSeconds) + "; 0: one frame)")
      ->check(number_in(0.0, kMaxMinGapSeconds, "a duration in seconds"));
  app->add_option("--profile", args->profile,
                  "Settings for a kind of corpus: general, or kicks (sparring: stances by the "
                  "legs, wider thresholds; docs/graph.md)")
      ->check(CLI::IsMember({"general", "kicks"}));
  app->add_option("--base", args->bases, "A base frame CLIP:FRAME you choose (repeatable)")
      ->check(frame_ref_check());
  app->add_option("--skeleton", args->skeleton,
                  "Character skeleton (.bvh, .asf, .fbx, .gltf, .glb, .dae) every clip is mapped "
                  "onto, rotations relative to each rig's rest pose (default: the first clip's)");
  app->add_option("--joint-map", args->joint_map,
                  "Joint names to map: lines 'clip_name character_name', # comments");
  app->add_option("--rest-pose", args->rest_poses,
                  "FILE:FRAME: that frame is the rest pose (T-pose) of its rig, the character's "
                  "or the clips', in place of the file's own (repeatable)");
  app->add_flag("--mirror", args->mirror,
                "Add the mirror image of every file as a clip of its own (NAME~m): left turns "
                "give right turns");
  app->add_flag("--mirror-hubs", args->mirror_hubs,
                "With --mirror: every hub comes with its mirror image, so that the graph is its "
                "own mirror image (a walk's edges are then steps, not cycles)")
      ->needs("--mirror");
  app->add_option("--match-contacts", args->match_contacts,
                  "on: a hub matches only frames whose feet touch the floor as its base's do; "
                  "off: any pose under the threshold (default: on, off with --profile kicks)")
      ->check(CLI::IsMember({"on", "off"}));
  app->add_flag("--json", args->json, "Print a JSON summary");
  app->add_flag("--quiet", args->quiet, "No progress bar");
  add_threads_option(*app, args->threads);
  app->get_option("--fps")->default_val(30.0);
  return {app, [args]() -> int {
            const auto t0 = std::chrono::steady_clock::now();
            auto files = motion_files_of(args->files);
            if (!files) return fail(files.error());
            args->files = std::move(*files);
            std::vector<std::string> inputs = args->files;
            inputs.insert(inputs.end(), {args->skeleton, args->joint_map, args->import.asf});
            for (const std::string& pose : args->rest_poses)
              inputs.push_back(split_motion_input(pose.substr(0, pose.rfind(':'))).file);
            if (int refused = refuse_output_over_inputs("-o", args->output, inputs)) return refused;
            StageReporter reporter(args->quiet);
            WorkerPool pool(args->threads);
            args->pool = &pool;
            auto built = run_build(*args, reporter);
            args->pool = nullptr;  // the pool ends with this call
            // Errors about an option carry no file: print them as they are.
            if (!built) return fail(built.error());
            const PoseFeatures* features = &built->features;
            const FatGraph* graph = &built->project.graph;
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            nlohmann::json summary = graph_summary(*features, *graph);
            summary["seconds"] = seconds;
            summary["mapping"] = mapping_summary(args->files, built->project.clips, built->mapping);
            summary["stage_seconds"] = reporter.stage_seconds();
            if (!args->output.empty()) {
              auto saved = save_project(args->output, built->project);
              if (!saved) return fail(saved.error());
            }
            if (args->json) {
              print_json(summary);
            } else {
              std::cout << summary["frames"] << " frames, " << graph->hubs.size() << " hubs, "
                        << graph->edges.size() << " edges, " << graph->fat_edges.size()
                        << " fat edges (" << seconds << " s)\n";
              print_mapping(built->project.clips, built->mapping);
              for (std::size_t h = 0; h < graph->hubs.size(); ++h)
                std::cout << "  hub " << h << ": base " << summary["hubs"][h]["base"]["clip"] << ":"
                          << summary["hubs"][h]["base"]["frame"] << ", "
                          << graph->hubs[h].matches.size() << " matches\n";
              for (std::size_t e = 0; e < graph->fat_edges.size(); ++e)
                std::cout << "  fat edge " << e << ": hub " << graph->fat_edges[e].from
                          << " -> hub " << graph->fat_edges[e].to << ", "
                          << graph->fat_edges[e].members.size() << " segments\n";
              std::cout << connected_parts_text(summary);
            }
            // The library's warnings, with the options that act on them.
            for (const std::string& w : built->warnings)
              std::cerr << "warning: " << w << " (options --pose-threshold, --base)\n";
            return 0;
          }};
}

}  // namespace fg::cli
