// `fatgraph convert IN OUT`: any supported motion to BVH (in metres or
// another unit), FBX (ASCII, through Assimp) or glTF 2.0 (.gltf, .glb;
// optionally with a skinned figure), picked by OUT's extension; optionally
// resampled and cut.
#include <charconv>
#include <iostream>

#include "cli_common.h"

namespace fg::cli {

namespace {

// "A:B" -> [A, B); either side may be empty ("A:" to the end, ":B" from 0).
bool parse_range(const std::string& text, int frames, int& first, int& last, std::string& why) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    why = "expected A:B (first frame, one past the last), got '" + text + "'";
    return false;
  }
  auto parse = [&](std::string_view s, int fallback, int& out) {
    if (s.empty()) {
      out = fallback;
      return true;
    }
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
  };
  const std::string_view all(text);
  if (!parse(all.substr(0, colon), 0, first) || !parse(all.substr(colon + 1), frames, last)) {
    why = "expected integers in A:B, got '" + text + "'";
    return false;
  }
  if (first < 0 || last > frames || first >= last) {
    why = "--frames " + text + " is not a non-empty range inside 0:" + std::to_string(frames);
    return false;
  }
  return true;
}

}  // namespace

Command add_convert_command(CLI::App& root) {
  struct Args {
    std::string in, out, frames, units;
    bool skin = false;
    ImportArgs import;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "convert", "Convert a motion file to BVH, FBX or glTF (metres, Y up), by OUT's extension");
  app->add_option("input", args->in,
                  "Motion file (.bvh, .amc, .fbx, .gltf, .glb or .dae; FILE:TAKE for one take)")
      ->required();
  app->add_option("output", args->out, "File to write: .bvh, .fbx, or .gltf / .glb (glTF 2.0)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& out) { return out.empty() ? std::string("expected a file name") : ""; },
          "FILE"));
  add_import_options(*app, args->import);
  app->add_option("--frames", args->frames, "Keep frames A:B (after resampling; B exclusive)");
  app->add_option("--units", args->units, "Unit of the written lengths, BVH only (default m)")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  app->add_flag("--skin", args->skin,
                "glTF only: add a skinned figure (a prism per bone) so any viewer shows a body");
  return {app, [args]() -> int {
            if (int refused =
                    refuse_output_over_inputs("output", args->out, {args->in, args->import.asf}))
              return refused;
            auto output = motion_output(args->out, args->skin, args->units);
            if (!output) return fail(output.error());
            auto loaded = load(args->in, args->import);
            if (!loaded) return fail(loaded.error());
            Motion m = std::move(loaded->motion);
            if (!args->frames.empty()) {
              int first = 0, last = 0;
              std::string why;
              if (!parse_range(args->frames, m.frame_count, first, last, why)) return fail(why);
              m = slice_frames(m, first, last);
            }
            if (auto s = save_motion(*output, m); !s) return fail(s.error());
            return 0;
          }};
}

}  // namespace fg::cli
