// `fatgraph edit NAME.fgproj OPERATION ...`: hand edits of a built project.
// Every operation parses its options, loads the project (which validates
// it), re-imports the clips with their stored settings when it needs the
// pose distances, calls the edit of offline/project_edit.h and saves the
// project atomically.
#include "command_edit.h"

#include <iostream>
#include <memory>
#include <optional>

#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/project_edit.h"

namespace fg::cli {

namespace {

nlohmann::json summary_json(const Project& p) {
  const int frames = clip_first_frames(p).back();
  nlohmann::json clips = nlohmann::json::array();
  for (const ProjectClip& c : p.clips) clips.push_back({{"path", c.path}, {"frames", c.frames}});
  nlohmann::json hubs = nlohmann::json::array();
  for (std::size_t h = 0; h < p.graph.hubs.size(); ++h) {
    const Hub& hub = p.graph.hubs[h];
    nlohmann::json matches = nlohmann::json::array();
    for (int f : hub.matches) matches.push_back(format_frame_ref(p, f));
    hubs.push_back({{"index", h},
                    {"base", format_frame_ref(p, hub.base)},
                    {"base_frame", hub.base},
                    {"user_base", hub.user_base},
                    {"match_count", hub.matches.size()},
                    {"matches", matches},
                    {"added", hub.added.size()},
                    {"removed", hub.removed.size()}});
  }
  nlohmann::json fats = nlohmann::json::array();
  for (std::size_t f = 0; f < p.graph.fat_edges.size(); ++f) {
    const FatEdge& fat = p.graph.fat_edges[f];
    fats.push_back({{"index", f},
                    {"from", fat.from},
                    {"to", fat.to},
                    {"members", fat.members},
                    {"name", fat.name}});
  }
  return {{"frames", frames},
          {"fps", p.fps},
          {"clips", clips},
          {"pose_threshold", p.pose_threshold},
          {"edge_threshold", p.edge_threshold},
          {"hubs", hubs},
          {"edges", p.graph.edges.size()},
          {"fat_edges", fats},
          {"assignments", p.graph.assignments.size()}};
}

void print_summary(const Project& p) {
  std::cout << p.clips.size() << " clip(s), " << clip_first_frames(p).back() << " frames at "
            << p.fps << " fps; pose threshold " << p.pose_threshold << ", edge threshold "
            << p.edge_threshold << "\n";
  std::cout << p.graph.hubs.size() << " hub(s):\n";
  for (std::size_t h = 0; h < p.graph.hubs.size(); ++h) {
    const Hub& hub = p.graph.hubs[h];
    std::cout << "  hub " << h << ": base " << format_frame_ref(p, hub.base)
              << (hub.user_base ? " (chosen)" : "") << ", " << hub.matches.size() << " matches";
    if (!hub.added.empty() || !hub.removed.empty())
      std::cout << " (" << hub.added.size() << " added, " << hub.removed.size()
                << " removed by hand)";
    std::cout << "\n";
  }
  std::cout << p.graph.edges.size() << " edge(s), " << p.graph.fat_edges.size()
            << " fat edge(s):\n";
  for (std::size_t f = 0; f < p.graph.fat_edges.size(); ++f) {
    const FatEdge& fat = p.graph.fat_edges[f];
    std::cout << "  fat edge " << f << (fat.name.empty() ? "" : " '" + fat.name + "'") << ": hub "
              << fat.from << " -> " << fat.to << ", " << fat.members.size() << " edge(s):";
    for (int e : fat.members) {
      const Edge& edge = p.graph.edges[static_cast<std::size_t>(e)];
      std::cout << " " << e << " [" << format_frame_ref(p, edge.first) << ".."
                << format_frame_ref(p, edge.end - 1) << "]";
    }
    std::cout << "\n";
  }
}

}  // namespace

Command add_edit_command(CLI::App& root) {
  struct Args {
    std::string project;
    bool quiet = false, json = false, alone = false;
    int hub = -1, edge = -1, fat_edge = -1;
    std::string frame, from, to, name;
    double pose_threshold = kDefaultPoseThreshold, edge_threshold = kDefaultEdgeThreshold;
    int min_matches = kDefaultMinMatches, hubs = 0;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "edit", "Edit a project's hubs, edges and fat edges by hand (saved atomically)");
  app->add_option("project", args->project, "Project file (.fgproj)")->required();
  app->add_flag("--quiet", args->quiet, "No progress line and no summary after an edit");
  add_threads_option(*app, args->threads);
  app->require_subcommand(1);
  app->fallthrough();

  auto hub_option = [&](CLI::App* s) {
    s->add_option("--hub", args->hub, "Hub index (see `edit P show`)")
        ->required()
        ->check(whole_number());
  };
  auto frame_option = [&](CLI::App* s, const char* name, std::string& into, const char* what) {
    s->add_option(
         name, into,
         std::string(what) + " as CLIP:FRAME (clip index or file stem, frame at the working rate)")
        ->required()
        ->check(frame_ref_check());
  };
  CLI::App* add_match = app->add_subcommand("add-match", "Add a match frame to a hub by hand");
  hub_option(add_match);
  frame_option(add_match, "--frame", args->frame, "The frame");
  CLI::App* remove_match =
      app->add_subcommand("remove-match", "Remove a match frame from a hub by hand");
  hub_option(remove_match);
  frame_option(remove_match, "--frame", args->frame, "The frame");
  CLI::App* move_match =
      app->add_subcommand("move-match", "Move a hub's match frame to another frame");
  hub_option(move_match);
  frame_option(move_match, "--from", args->from, "The match frame");
  frame_option(move_match, "--to", args->to, "Its new frame");
  CLI::App* set_base =
      app->add_subcommand("set-base", "Give a hub a new base frame and recompute its match set");
  hub_option(set_base);
  frame_option(set_base, "--frame", args->frame, "The new base");
  CLI::App* add_hub =
      app->add_subcommand("add-hub", "Add a hub with this base frame and its match set");
  frame_option(add_hub, "--frame", args->frame, "The base");
  CLI::App* remove_hub = app->add_subcommand("remove-hub", "Remove a hub");
  hub_option(remove_hub);
  CLI::App* thresholds =
      app->add_subcommand("thresholds", "Change thresholds and rebuild (hand edits are kept)");
  CLI::Option* pose_opt =
      thresholds->add_option("--pose-threshold", args->pose_threshold, "Pose threshold")
          ->check(positive_number(1e300, "a threshold"));
  CLI::Option* edge_opt =
      thresholds->add_option("--edge-threshold", args->edge_threshold, "Edge threshold")
          ->check(positive_number(1e300, "a threshold"));
  CLI::Option* min_opt =
      thresholds->add_option("--min-matches", args->min_matches, "Smallest match set worth a hub")
          ->check(count_in(kMinMatchesLeast, kMaxMinMatches));
  CLI::Option* hubs_opt =
      thresholds->add_option("--hubs", args->hubs, "Automatic hubs (0 = as many as qualify)")
          ->check(count_in(0, kMaxAutomaticHubs));
  CLI::App* move_edge = app->add_subcommand(
      "move-edge", "Move an edge into another fat edge, or into one of its own");
  move_edge->add_option("--edge", args->edge, "Edge index")->required()->check(whole_number());
  CLI::Option* to_fat =
      move_edge->add_option("--to-fat-edge", args->fat_edge, "Target fat edge index")
          ->check(whole_number());
  CLI::Option* alone =
      move_edge->add_flag("--alone", args->alone, "Give the edge a fat edge of its own");
  to_fat->excludes(alone);
  alone->excludes(to_fat);
  CLI::App* rename =
      app->add_subcommand("rename", "Name a fat edge (e.g. walk, kick_left_high; empty clears)");
  rename->add_option("--fat-edge", args->fat_edge, "Fat edge index")
      ->required()
      ->check(whole_number());
  rename->add_option("--name", args->name, "The name")->required();
  CLI::App* show = app->add_subcommand("show", "Print the hubs and fat edges");
  show->add_flag("--json", args->json, "As JSON");

  return {app, [=]() -> int {
            // Edits rebuild through the library's shared pool: size it
            // before anything uses it.
            if (!WorkerPool::set_shared_size(args->threads))
              return fail("--threads: the worker pool was already started");
            // What was read, so that a save never replaces another command's save.
            FileStamp stamp;
            auto loaded = load_project(args->project, &stamp);
            if (!loaded) return fail(loaded.error());
            Project project = std::move(*loaded);
            FatGraph& graph = project.graph;

            if (show->parsed()) {
              if (args->json)
                print_json(summary_json(project));
              else
                print_summary(project);
              return 0;
            }
            auto frame_ref = [&](const char* option,
                                 const std::string& text) -> std::optional<int> {
              auto f = parse_frame_ref(project, text);
              if (!f) {
                fail(std::string(option) + " " + f.error().message);
                return std::nullopt;
              }
              return *f;
            };
            auto save = [&]() -> int {
              if (auto st = save_project(args->project, project, &stamp); !st)
                return fail(st.error());
              if (!args->quiet)
                std::cout << "saved " << args->project << ": " << graph.hubs.size() << " hub(s), "
                          << graph.edges.size() << " edge(s), " << graph.fat_edges.size()
                          << " fat edge(s)\n";
              return 0;
            };

            // The edits' errors are about this project: name it.
            auto refused = [&](Error error) {
              if (error.file.empty()) error.file = args->project;
              return fail(error);
            };

            if (rename->parsed()) {  // needs no distances
              if (auto st = rename_fat_edge(project, args->fat_edge, args->name); !st)
                return refused(st.error());
              return save();
            }

            // Everything else needs the pose distances of the corpus.
            auto clips = import_project_clips(project, terminal_progress("import", args->quiet));
            if (!clips) return fail(clips.error());
            auto features = build_project_features(project, *clips);
            if (!features) return fail(features.error());
            const auto progress =
                terminal_progress(thresholds->parsed() ? "build" : "edges", args->quiet);
            auto saved = [&](const Result<EditOutcome>& outcome) -> int {
              if (!outcome) return refused(outcome.error());
              if (!args->quiet)
                for (const std::string& name : outcome->lost_names)
                  std::cerr << "fatgraph: note: no rebuilt fat edge holds the edges of '" << name
                            << "'; the name was dropped\n";
              return save();
            };

            if (add_match->parsed()) {
              const auto f = frame_ref("--frame", args->frame);
              if (!f) return 1;
              return saved(fg::add_match(project, *features, args->hub, *f, progress));
            }
            if (remove_match->parsed()) {
              const auto f = frame_ref("--frame", args->frame);
              if (!f) return 1;
              return saved(fg::remove_match(project, *features, args->hub, *f, progress));
            }
            if (move_match->parsed()) {
              const auto from = frame_ref("--from", args->from);
              const auto to = frame_ref("--to", args->to);
              if (!from || !to) return 1;
              return saved(fg::move_match(project, *features, args->hub, *from, *to, progress));
            }
            if (set_base->parsed()) {
              const auto f = frame_ref("--frame", args->frame);
              if (!f) return 1;
              return saved(fg::set_base(project, *features, args->hub, *f, progress));
            }
            if (add_hub->parsed()) {
              const auto f = frame_ref("--frame", args->frame);
              if (!f) return 1;
              return saved(fg::add_hub(project, *features, *f, progress));
            }
            if (remove_hub->parsed())
              return saved(fg::remove_hub(project, *features, args->hub, progress));
            if (move_edge->parsed()) {
              if (args->alone)
                return saved(move_edge_alone(project, *features, args->edge, progress));
              if (to_fat->count() == 0) return fail("move-edge: give --to-fat-edge F or --alone");
              return saved(fg::move_edge(project, *features, args->edge, args->fat_edge, progress));
            }
            if (thresholds->parsed()) {
              ThresholdChange change;
              if (pose_opt->count()) change.pose_threshold = args->pose_threshold;
              if (edge_opt->count()) change.edge_threshold = args->edge_threshold;
              if (min_opt->count()) change.min_matches = args->min_matches;
              if (hubs_opt->count()) change.hubs = args->hubs;
              return saved(set_thresholds(project, *features, change, progress));
            }
            return 2;
          }};
}

}  // namespace fg::cli
