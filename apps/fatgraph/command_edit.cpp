// `fatgraph edit NAME.fgproj OPERATION ...`: hand edits of a built project.
// Every operation loads the project (which validates it), re-imports the
// clips with their stored settings when it needs the pose distances,
// rebuilds what the edit affects and saves the project atomically.
#include "command_edit.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/project.h"

namespace fg::cli {

namespace {

using EdgeKey = std::tuple<int, int, int>;  // clip, first, last: how an edge survives a rebuild

EdgeKey key_of(const Edge& e) { return {e.clip, e.first, e.last}; }

bool contains(const std::vector<int>& v, int x) {
  return std::binary_search(v.begin(), v.end(), x);
}
void insert_sorted(std::vector<int>& v, int x) {
  const auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it == v.end() || *it != x) v.insert(it, x);
}
void erase_value(std::vector<int>& v, int x) {
  v.erase(std::remove(v.begin(), v.end(), x), v.end());
}

// Fat edge names belong to the edges they hold: after a rebuild a new fat
// edge without a name takes the name of the old fat edge that held one of
// its members (each name used once).
void carry_names(const FatGraph& before, FatGraph& after) {
  std::map<EdgeKey, std::string> named;
  for (const FatEdge& f : before.fat_edges)
    if (!f.name.empty())
      for (int e : f.members)
        named.emplace(key_of(before.edges[static_cast<std::size_t>(e)]), f.name);
  auto used = [&](const std::string& name) {
    return std::any_of(after.fat_edges.begin(), after.fat_edges.end(),
                       [&](const FatEdge& f) { return f.name == name; });
  };
  for (FatEdge& f : after.fat_edges) {
    if (!f.name.empty()) continue;
    for (int e : f.members) {
      const auto it = named.find(key_of(after.edges[static_cast<std::size_t>(e)]));
      if (it != named.end() && !used(it->second)) {
        f.name = it->second;
        break;
      }
    }
  }
}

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
                << format_frame_ref(p, edge.last) << "]";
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
    double pose_threshold = 0.0, edge_threshold = 0.0;
    int min_matches = 0, hubs = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "edit", "Edit a project's hubs, edges and fat edges by hand (saved atomically)");
  app->add_option("project", args->project, "Project file (.fgproj)")->required();
  app->add_flag("--quiet", args->quiet, "No progress line and no summary after an edit");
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
          ->check(whole_number());
  CLI::Option* hubs_opt =
      thresholds->add_option("--hubs", args->hubs, "Automatic hubs (0 = as many as qualify)")
          ->check(CLI::Range(0, kMaxAutomaticHubs));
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

  return {
      app, [=]() -> int {
        // What was read, so that a save never replaces another command's save.
        FileStamp stamp;
        auto loaded = load_project(args->project, &stamp);
        if (!loaded) return fail(loaded.error());
        Project project = std::move(*loaded);
        FatGraph& graph = project.graph;
        const int hub_count = static_cast<int>(graph.hubs.size());

        if (show->parsed()) {
          if (args->json)
            print_json(summary_json(project));
          else
            print_summary(project);
          return 0;
        }
        auto frame_ref = [&](const char* option, const std::string& text) -> std::optional<int> {
          auto f = parse_frame_ref(project, text);
          if (!f) {
            fail(std::string(option) + " " + f.error().message);
            return std::nullopt;
          }
          return *f;
        };
        auto check_hub = [&]() {
          if (args->hub < hub_count) return true;
          fail("--hub " + std::to_string(args->hub) + " out of range (" +
               std::to_string(hub_count) + " hubs)");
          return false;
        };
        if ((add_match->parsed() || remove_match->parsed() || move_match->parsed() ||
             set_base->parsed() || remove_hub->parsed()) &&
            !check_hub())
          return 1;

        auto save = [&]() -> int {
          if (auto st = save_project(args->project, project, &stamp); !st) return fail(st.error());
          if (!args->quiet)
            std::cout << "saved " << args->project << ": " << graph.hubs.size() << " hub(s), "
                      << graph.edges.size() << " edge(s), " << graph.fat_edges.size()
                      << " fat edge(s)\n";
          return 0;
        };

        if (rename->parsed()) {  // needs no distances
          const int n = static_cast<int>(graph.fat_edges.size());
          if (args->fat_edge >= n)
            return fail("--fat-edge " + std::to_string(args->fat_edge) + " out of range (" +
                        std::to_string(n) + " fat edges)");
          for (int f = 0; f < n; ++f)
            if (f != args->fat_edge && !args->name.empty() &&
                graph.fat_edges[static_cast<std::size_t>(f)].name == args->name)
              return fail("--name '" + args->name + "' is already the name of fat edge " +
                          std::to_string(f));
          graph.fat_edges[static_cast<std::size_t>(args->fat_edge)].name = args->name;
          return save();
        }

        // Everything else needs the pose distances of the corpus.
        auto clips = import_project_clips(project, terminal_progress("import", args->quiet));
        if (!clips) return fail(clips.error());
        auto features = build_project_features(project, *clips);
        if (!features) return fail(features.error());
        const FatGraph before = graph;
        auto rebuild = [&]() -> int {
          if (auto st = rebuild_edges(*features, graph, project.edge_threshold,
                                      terminal_progress("edges", args->quiet));
              !st)
            return fail(st.error());
          carry_names(before, graph);
          return save();
        };
        auto match_set = [&](int base) -> std::optional<std::vector<int>> {
          for (int h = 0; h < hub_count; ++h)
            if (h != args->hub && graph.hubs[static_cast<std::size_t>(h)].base == base) {
              fail("--frame " + format_frame_ref(project, base) + " is already the base of hub " +
                   std::to_string(h));
              return std::nullopt;
            }
          auto m = find_match_set(*features, base, project.pose_threshold, min_gap_frames(project));
          if (!m) {
            fail(m.error());
            return std::nullopt;
          }
          return std::move(*m);
        };
        Hub* hub = args->hub >= 0 && args->hub < hub_count
                       ? &graph.hubs[static_cast<std::size_t>(args->hub)]
                       : nullptr;
        const std::string hub_name = "hub " + std::to_string(args->hub);

        // Hand edits of a match set, recorded so that a rebuild keeps them.
        auto add = [&](int f) {
          if (contains(hub->removed, f))
            erase_value(hub->removed, f);  // an automatic match the user had removed
          else
            insert_sorted(hub->added, f);
          insert_sorted(hub->matches, f);
        };
        auto remove = [&](int f) {
          erase_value(hub->matches, f);
          if (contains(hub->added, f))
            erase_value(hub->added, f);
          else
            insert_sorted(hub->removed, f);
        };
        auto check_can_add = [&](int f) {
          if (!contains(hub->matches, f)) return true;
          fail(format_frame_ref(project, f) + " is already a match of " + hub_name);
          return false;
        };
        auto check_can_remove = [&](int f) {
          if (f == hub->base) {
            fail(format_frame_ref(project, f) + " is the base of " + hub_name +
                 "; use set-base to move it");
            return false;
          }
          if (contains(hub->matches, f)) return true;
          fail(format_frame_ref(project, f) + " is not a match of " + hub_name);
          return false;
        };

        if (add_match->parsed()) {
          const auto f = frame_ref("--frame", args->frame);
          if (!f || !check_can_add(*f)) return 1;
          add(*f);
          return rebuild();
        }
        if (remove_match->parsed()) {
          const auto f = frame_ref("--frame", args->frame);
          if (!f || !check_can_remove(*f)) return 1;
          remove(*f);
          return rebuild();
        }
        if (move_match->parsed()) {
          const auto from = frame_ref("--from", args->from);
          const auto to = frame_ref("--to", args->to);
          if (!from || !to || !check_can_remove(*from) || !check_can_add(*to)) return 1;
          remove(*from);
          add(*to);
          return rebuild();
        }
        if (set_base->parsed() || add_hub->parsed()) {
          const auto f = frame_ref("--frame", args->frame);
          if (!f) return 1;
          if (add_hub->parsed()) args->hub = -1;
          auto matches = match_set(*f);
          if (!matches) return 1;
          Hub fresh;
          fresh.base = *f;
          fresh.matches = std::move(*matches);
          fresh.user_base = true;
          if (add_hub->parsed())
            graph.hubs.push_back(std::move(fresh));
          else
            *hub = std::move(fresh);
          return rebuild();
        }
        if (remove_hub->parsed()) {
          graph.hubs.erase(graph.hubs.begin() + args->hub);
          return rebuild();
        }
        if (move_edge->parsed()) {
          const int n = static_cast<int>(graph.edges.size());
          if (args->edge >= n)
            return fail("--edge " + std::to_string(args->edge) + " out of range (" +
                        std::to_string(n) + " edges)");
          if (!args->alone && to_fat->count() == 0)
            return fail("move-edge: give --to-fat-edge F or --alone");
          const Edge& edge = graph.edges[static_cast<std::size_t>(args->edge)];
          EdgeAssignment a;
          a.clip = edge.clip, a.first = edge.first, a.last = edge.last;
          a.alone = args->alone;
          const int current = fat_edge_of(graph, args->edge);
          if (args->alone) {
            if (current >= 0 &&
                graph.fat_edges[static_cast<std::size_t>(current)].members.size() == 1)
              return fail("edge " + std::to_string(args->edge) + " is already alone in fat edge " +
                          std::to_string(current));
          } else {
            const int nf = static_cast<int>(graph.fat_edges.size());
            if (args->fat_edge >= nf)
              return fail("--to-fat-edge " + std::to_string(args->fat_edge) + " out of range (" +
                          std::to_string(nf) + " fat edges)");
            const FatEdge& target = graph.fat_edges[static_cast<std::size_t>(args->fat_edge)];
            if (current == args->fat_edge)
              return fail("edge " + std::to_string(args->edge) + " is already in fat edge " +
                          std::to_string(args->fat_edge));
            if (target.from != edge.from || target.to != edge.to)
              return fail("edge " + std::to_string(args->edge) + " joins hubs " +
                          std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                          " but fat edge " + std::to_string(args->fat_edge) + " joins " +
                          std::to_string(target.from) + " -> " + std::to_string(target.to));
            const Edge& with = graph.edges[static_cast<std::size_t>(target.members.front())];
            a.with_clip = with.clip, a.with_first = with.first, a.with_last = with.last;
          }
          // The newest decision about an edge replaces older ones.
          std::erase_if(graph.assignments, [&](const EdgeAssignment& o) {
            return o.clip == a.clip && o.first == a.first && o.last == a.last;
          });
          graph.assignments.push_back(a);
          return rebuild();
        }
        if (thresholds->parsed()) {
          if (pose_opt->count()) project.pose_threshold = args->pose_threshold;
          if (edge_opt->count()) project.edge_threshold = args->edge_threshold;
          if (min_opt->count()) project.min_matches = args->min_matches;
          if (hubs_opt->count()) project.hubs = args->hubs;
          GraphBuildOptions options = graph_build_options(project);
          options.progress = terminal_progress("build", args->quiet);
          auto built = build_fat_graph(*features, options, &before);
          if (!built) return fail(built.error());
          graph = std::move(*built);
          // Store the thresholds the builder actually used.
          if (graph.pose_threshold > 0.0) project.pose_threshold = graph.pose_threshold;
          if (graph.edge_threshold > 0.0) project.edge_threshold = graph.edge_threshold;
          graph.pose_threshold = project.pose_threshold;
          graph.edge_threshold = project.edge_threshold;
          carry_names(before, graph);
          return save();
        }
        return 2;
      }};
}

}  // namespace fg::cli
