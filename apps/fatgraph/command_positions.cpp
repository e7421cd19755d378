// `fatgraph positions FILE --frame K`: world position of every joint, for
// cross-checks against other tools (Blender, other readers).
#include <cstdio>
#include <iostream>
#include <vector>

#include "cli_common.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg::cli {

Command add_positions_command(CLI::App& root) {
  struct Args {
    std::string file;
    int frame = 0;
    ImportArgs import;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("positions", "Print every joint's world position (metres) at one frame");
  app->add_option("file", args->file, "Motion file (.bvh, .amc, .fbx, .gltf, .glb or .dae; FILE:TAKE for one take)")->required();
  app->add_option("--frame", args->frame, "Frame index (0-based, after resampling)")->required();
  add_import_options(*app, args->import);
  app->add_flag("--json", args->json, "Print JSON instead of text");
  return {app, [args]() -> int {
            auto loaded = load(args->file, args->import);
            if (!loaded) return fail(loaded.error());
            const Motion& m = loaded->motion;
            if (m.frame_count == 0) return fail(args->file + ": the file has no frames");
            if (args->frame < 0 || args->frame >= m.frame_count)
              return fail(args->file + ": --frame " + std::to_string(args->frame) +
                          " is outside 0.." + std::to_string(m.frame_count - 1));
            std::vector<Transform> globals(static_cast<std::size_t>(m.joint_count()));
            forward_kinematics(m, args->frame, globals);
            if (args->json) {
              nlohmann::json j;
              j["frame"] = args->frame;
              j["joints"] = nlohmann::json::array();
              for (int k = 0; k < m.joint_count(); ++k) {
                const Vec3 p = globals[static_cast<std::size_t>(k)].translation;
                j["joints"].push_back(
                    {{"name", m.skeleton.names[static_cast<std::size_t>(k)]},
                     {"position", {json_number(p.x), json_number(p.y), json_number(p.z)}}});
              }
              print_json(j);
              return 0;
            }
            for (int k = 0; k < m.joint_count(); ++k) {
              const Vec3 p = globals[static_cast<std::size_t>(k)].translation;
              std::printf("%-24s %10.5f %10.5f %10.5f\n",
                          m.skeleton.names[static_cast<std::size_t>(k)].c_str(),
                          static_cast<double>(p.x), static_cast<double>(p.y),
                          static_cast<double>(p.z));
            }
            return 0;
          }};
}

}  // namespace fg::cli
