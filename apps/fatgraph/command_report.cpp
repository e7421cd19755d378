// `fatgraph report NAME.fgproj -o DIR`: the pictures and summary of an
// authored graph: a timeline like Shin & Oh's Figure 1, the distance matrix
// heat map, and summary.json / summary.txt.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command_build.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/fat_edge_stats.h"
#include "fatgraph/offline/heatmap.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/timeline_image.h"

namespace fg::cli {

namespace {

std::string hex(const std::array<unsigned char, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

std::string seconds_text(double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f-%.2f s", a, b);
  return buf;
}

}  // namespace

Status write_report_pictures(const Project& project, const PoseFeatures& features,
                             const std::string& dir, int width, bool quiet, WorkerPool* pool) {
  std::vector<ClipLabel> labels;
  for (const ProjectClip& c : project.clips) labels.push_back({clip_name(c), c.frames});
  TimelineOptions to;
  to.width = width;
  to.fps = project.fps;
  if (auto s = write_timeline(dir + "timeline.png", labels, project.graph, to); !s) return s;
  DistanceImage heat(features.frame_count(), 1024);
  DistanceRunOptions run;
  run.pool = pool;
  run.progress = terminal_progress("distance", quiet);
  auto streamed = for_each_distance_block(
      features, [&](const DistanceBlock& b) { heat.add(b); }, run);
  if (!streamed) return streamed.error();
  return heat.write_picture(dir + "distance.png", labels, project.fps);
}

Command add_report_command(CLI::App& root) {
  struct Args {
    std::string project, dir;
    int width = 1600;
    bool quiet = false, json = false;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("report", "Timeline and distance pictures and a summary of a project");
  app->add_option("project", args->project, "Project file (.fgproj)")->required();
  app->add_option("-o,--output", args->dir,
                  "Folder to write timeline.png, distance.png, summary.json/txt")
      ->required();
  app->add_option("--width", args->width, "Timeline width in pixels")->check(count_in(320, 16384));
  app->add_flag("--json", args->json, "Also print the summary as JSON");
  app->add_flag("--quiet", args->quiet, "No progress line");
  add_threads_option(*app, args->threads);
  return {app, [args]() -> int {
            auto project = load_project(args->project);
            if (!project) return fail(project.error());
            const std::vector<std::string> inputs = project_inputs(args->project, *project);
            for (const char* name : {"timeline.png", "distance.png", "summary.json", "summary.txt"})
              if (int refused = refuse_output_over_inputs("-o", args->dir + "/" + name, inputs))
                return refused;
            auto clips = import_project_clips(*project);
            if (!clips) return fail(clips.error());
            auto features = build_project_features(*project, *clips);
            if (!features) return fail(features.error());
            std::error_code ec;
            std::filesystem::create_directories(args->dir, ec);
            if (ec) return fail(args->dir + ": cannot create the folder: " + ec.message());
            const std::string dir = args->dir + "/";
            const FatGraph& g = project->graph;

            WorkerPool pool(args->threads);
            if (auto s = write_report_pictures(*project, *features, dir, args->width, args->quiet,
                                               &pool);
                !s)
              return fail(s.error());

            nlohmann::json summary = graph_summary(*features, g);
            summary["project"] = args->project;
            for (std::size_t h = 0; h < g.hubs.size(); ++h) {
              summary["hubs"][h]["colour"] = hex(hub_colour(static_cast<int>(h)));
              summary["hubs"][h]["base_ref"] = format_frame_ref(*project, g.hubs[h].base);
            }
            std::vector<const Motion*> motions;
            for (const Motion& m : *clips) motions.push_back(&m);
            auto stats = fat_edge_stats(motions, g, features->height());
            if (!stats) return fail(Error{args->project, 0, stats.error().message});
            for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
              const FatEdgeStats& st = (*stats)[k];
              nlohmann::json& j = summary["fat_edges"][k];
              j["colour"] = hex(fat_edge_colour(g, static_cast<int>(k)));
              j["segments"] = st.segments;
              j["seconds_min"] = st.seconds_min;
              j["seconds_max"] = st.seconds_max;
              j["fastest_effector"] = st.fastest_effector;
              j["peak_speed_m_s"] = st.peak_speed;
              j["peak_height"] = st.peak_height;  // fraction of the body height over the floor
              j["kicks_left"] = st.kicks_left;
              j["kicks_right"] = st.kicks_right;
            }
            std::ostringstream text;
            text << "fatgraph report of " << args->project << "\n"
                 << features->frame_count() << " frames in " << project->clips.size()
                 << " clips at " << project->fps << " fps; pose threshold " << g.pose_threshold
                 << ", edge threshold " << g.edge_threshold << "\n"
                 << g.hubs.size() << " hubs, " << g.edges.size() << " edges, " << g.fat_edges.size()
                 << " fat edges\n\ntimeline.png: one bar per clip (same time scale); segments "
                    "coloured by fat edge\n"
                 << "(grey: a fat edge of one segment; light grey: in no edge); ticks mark hub "
                    "frames, the base wider.\n\n";
            for (std::size_t h = 0; h < g.hubs.size(); ++h)
              text << "hub " << h << " (" << hex(hub_colour(static_cast<int>(h))) << "): base "
                   << format_frame_ref(*project, g.hubs[h].base) << ", " << g.hubs[h].matches.size()
                   << " matches\n";
            for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
              const FatEdge& fe = g.fat_edges[k];
              text << "fat edge " << k << " (" << hex(fat_edge_colour(g, static_cast<int>(k)))
                   << ")" << (fe.name.empty() ? "" : " '" + fe.name + "'") << ": hub " << fe.from
                   << " -> hub " << fe.to << ", " << fe.members.size() << " segments of "
                   << summary["fat_edges"][k]["frames_min"] << "-"
                   << summary["fat_edges"][k]["frames_max"] << " frames ("
                   << seconds_text((*stats)[k].seconds_min, (*stats)[k].seconds_max) << ")";
              const FatEdgeStats& st = (*stats)[k];
              if (!st.fastest_effector.empty()) {
                char buf[160];
                std::snprintf(buf, sizeof buf,
                              "; fastest %s at %.2f m/s, up to %.0f%% of the height over the floor",
                              st.fastest_effector.c_str(), st.peak_speed, 100.0 * st.peak_height);
                text << buf;
              }
              if (st.kicks_left + st.kicks_right > 0)
                text << "; kicks: " << st.kicks_left << " left, " << st.kicks_right << " right";
              text << "\n";
            }
            text << connected_parts_text(summary);
            auto json_saved =
                write_file_atomically(dir + "summary.json", [&](std::ostream& out) -> Status {
                  out << utf8_json(summary).dump(2) << "\n";
                  return Ok{};
                });
            if (!json_saved) return fail(json_saved.error());
            auto text_saved =
                write_file_atomically(dir + "summary.txt", [&](std::ostream& out) -> Status {
                  out << text.str();
                  return Ok{};
                });
            if (!text_saved) return fail(text_saved.error());
            if (args->json)
              print_json(summary);
            else
              std::cout << text.str() << "written: " << dir
                        << "{timeline.png, distance.png, summary.json, summary.txt}\n";
            return 0;
          }};
}

}  // namespace fg::cli
