// `fatgraph info FILE`: what is in a motion file.
#include <iostream>
#include <set>

#include "cli_common.h"
#include "fatgraph/core/body_root.h"
#include "fatgraph/io/up_axis.h"

namespace fg::cli {

Command add_info_command(CLI::App& root) {
  struct Args {
    std::string file;
    ImportArgs import;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "info", "Print joints, frames, rate, duration and height of a motion file");
  app->add_option("file", args->file, "Motion file (.bvh, .amc, .fbx, .gltf, .glb or .dae; FILE:TAKE for one take)")->required();
  add_import_options(*app, args->import);
  app->add_flag("--json", args->json, "Print JSON instead of text");
  return {app, [args]() -> int {
            auto loaded = load(args->file, args->import);
            if (!loaded) return fail(loaded.error());
            const Motion& m = loaded->motion;
            // The joint that carries the body: differs from the file's root
            // when the exporter put a static root above the hips.
            const std::string& body_root =
                m.skeleton.names[static_cast<std::size_t>(find_body_root(m))];
            // After --up: "y" when the clip is now upright, "z" when the file
            // is Z-up and --up z was not given, empty when it cannot tell.
            const std::optional<UpAxis> up = detect_up_axis(m);
            std::set<std::string> orders;
            for (int j = 0; j < m.joint_count(); ++j)
              orders.insert(
                  std::string(to_string(m.skeleton.rotation_orders[static_cast<std::size_t>(j)])));
            if (args->json) {
              nlohmann::json j;
              j["file"] = args->file;
              j["format"] = loaded->format;
              j["joints"] = m.joint_count();
              j["end_sites"] = m.skeleton.end_sites.size();
              j["frames"] = m.frame_count;
              j["fps"] = m.fps();
              j["duration_s"] = m.duration();
              j["height_m"] = loaded->height_m;
              j["scale"] = loaded->scale;
              j["scale_detected"] = loaded->scale_detected;
              j["source_fps"] = loaded->source_fps;
              j["source_frames"] = loaded->source_frames;
              j["channel_orders"] = orders;
              j["joint_names"] = m.skeleton.names;
              j["body_root"] = body_root;
              j["up"] = up ? nlohmann::json(to_string(*up)) : nlohmann::json();
              if (!loaded->skeleton_path.empty()) j["skeleton_file"] = loaded->skeleton_path;
              print_json(j);
              return 0;
            }
            std::cout << args->file << " (" << loaded->format << ")\n"
                      << "  joints:    " << m.joint_count() << " (+" << m.skeleton.end_sites.size()
                      << " end sites)\n"
                      << "  frames:    " << m.frame_count << " at " << m.fps() << " fps ("
                      << m.duration() << " s)\n"
                      << "  height:    " << loaded->height_m << " m (scale " << loaded->scale
                      << (loaded->scale_detected ? " m/unit, detected)\n" : " m/unit, given)\n")
                      << "  rotations:";
            for (const auto& o : orders) std::cout << " " << o;
            std::cout << "\n  root:      " << m.skeleton.names[0] << "\n"
                      << "  body root: " << body_root
                      << (body_root == m.skeleton.names[0] ? "\n" : " (below a static root)\n")
                      << "  up:        "
                      << (!up                 ? "cannot tell (no head joint, or not upright)\n"
                          : *up == UpAxis::kY ? "y\n"
                                              : "z (the file is Z-up: pass --up z)\n");
            return 0;
          }};
}

}  // namespace fg::cli
