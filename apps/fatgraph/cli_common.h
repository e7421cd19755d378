// What every `fatgraph` subcommand shares: the motion import options, the
// way errors are reported, and JSON output.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/motion_files.h"
#include "progress_bar.h"

namespace fg {
struct Project;
}  // namespace fg

namespace fg::cli {

// Raw option strings as typed, turned into ImportOptions after parsing so
// that "--scale auto" and bad numbers get one clear message.
struct ImportArgs {
  std::string scale = "auto";
  double fps = 0.0;
  double source_fps = 0.0;
  std::string asf;
  std::string up = "y";
};

// Highest rate any command accepts (import.h refuses higher ones too).
inline constexpr double kMaxFps = 10000.0;

// The one parser of numbers typed on the command line: decimal digits with
// an optional '-', point and exponent, and nothing else. NaN, infinities,
// hexadecimal ("0x10", which CLI11 itself takes as 16), a '+', spaces and
// values past a double's range are refused (nullopt).
std::optional<double> parse_cli_number(std::string_view text);

// A check for options that must be a finite number in (0, max]: refuses
// NaN, infinities and 0 at parse time (a usage error, exit 2).
CLI::Validator positive_number(double max, const std::string& what);

// A check for options that must be a number (parse_cli_number) in
// [min, max]; CLI::Range lets NaN through and CLI11 reads hexadecimal.
CLI::Validator number_in(double min, double max, const std::string& what);

// A check for integer options: decimal digits only (no sign, exponent or
// hexadecimal) and a value in [min, max].
CLI::Validator count_in(std::int64_t min, std::int64_t max);

// A check for seeds: a whole number from 0 to 2^64-1 in decimal. CLI11
// alone turns "-1", "2^64" and "1e23" into 2^64-1, so different seeds would
// silently give the same output. `max` for a seed that a file keeps (a
// project's are signed 64-bit JSON integers).
CLI::Validator seed_number(std::uint64_t max = UINT64_MAX);

// A check for counts and indices: digits only (CLI11's own NonNegativeNumber
// prints DBL_MAX in full, and "-1" would wrap in an unsigned option). The
// option's type still refuses values it cannot hold.
CLI::Validator whole_number();

// A check that an option is of the form CLIP:FRAME (check_frame_ref_syntax
// in offline/project.h), for build --base and edit's frame options.
CLI::Validator frame_ref_check();

// Most threads any command accepts (--threads).
inline constexpr int kMaxThreads = 1024;

// Adds --threads N (0, the default, = every core) to a command that
// computes on a worker pool; the value is a usage error outside 0..kMaxThreads.
void add_threads_option(CLI::App& command, int& threads);

// Whether two paths name the same existing file (an output that would
// replace an input).
bool same_file(const std::string& a, const std::string& b);

// The output guard of every command that writes: when `output` (given by
// `option`, e.g. "-o") is one of `inputs` by identity (core/output_guard.h:
// same device and inode, through symlinks and hard links), prints one line
// and returns 2 (a usage error); returns 0 when it is none of them.
int refuse_output_over_inputs(const std::string& option, const std::string& output,
                              const std::vector<std::string>& inputs);

// The files a loaded project reads: the project file itself, its clips (and
// their ASF skeletons) and its character skeleton, for the output guard.
std::vector<std::string> project_inputs(const std::string& project_path, const Project& project);

// Adds --scale, --fps, --source-fps, --asf and --up to a subcommand.
void add_import_options(CLI::App& command, ImportArgs& args);

// Validated options, or an Error naming the offending option.
Result<ImportOptions> to_import_options(const ImportArgs& args);

// Loads a motion with the user's options (the common path of every command).
Result<ImportedMotion> load(const std::string& path, const ImportArgs& args);

// Where `convert` and `synth` write a motion: the writer is picked by the
// output's extension (any letter case): .bvh, .fbx (through Assimp), or
// .gltf / .glb for glTF 2.0.
struct MotionOutput {
  std::string path;
  bool gltf = false;
  bool fbx = false;
  bool skin = false;        // glTF only: the generated skinned figure
  double unit_scale = 1.0;  // BVH only: written length per metre
};

// The output for `path` with the command's --skin and --units (`units`
// empty when not given; "m", "cm" or "mm"). Checked before any work so that
// nothing is computed for a file that cannot be written. Errors name the
// file: an extension that picks no writer, --skin for a BVH or FBX, a unit
// other than metres for glTF (which is metres by definition) or other than
// centimetres for FBX (which the writer always uses and declares).
Result<MotionOutput> motion_output(const std::string& path, bool skin, const std::string& units);

// Writes `m` (metres, Y up) as `out` says, atomically.
Status save_motion(const MotionOutput& out, const Motion& m);

// A synthetic walking clip (offline/synthetic_walk.h) of about `seconds` at
// `fps`, for the benchmarks on machines without ../shared/mocap.
Motion synthetic_bench_clip(double seconds, double fps);

// The subcommand being run, so that fail() can name its flags (main sets it).
void set_running_command(const CLI::App* command);

// The running command's flag that sets a library parameter, or "" when it
// has none: library option fields are named as the flags are, with '_' for
// '-' ("source_fps" is --source-fps).
std::string flag_for_field(const std::string& field);

// Prints "fatgraph: error: <message>" to stderr; returns exit status 1. An
// error about a parameter the running command takes as a flag ends with
// "(option --flag)": the libraries speak of parameters, the tool of flags.
int fail(const Error& error);
int fail(const std::string& message);

// `v` as help texts show a library default: shortest decimal ("0.05").
std::string decimal_text(double v);

// The double nearest to the shortest decimal text of `f`, so that JSON shows
// 0.1 rather than 0.09999999403953552 for a float.
double json_number(float f);

// `j` with every string that is not valid UTF-8 made so, its stray bytes
// written as "\xNN" (names in motion files and file names need not be
// UTF-8, JSON must be).
nlohmann::json utf8_json(const nlohmann::json& j);

// Prints JSON (indented, through utf8_json) to stdout.
void print_json(const nlohmann::json& j);

// Subcommands: each registers itself and sets `run` to its body.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// The CPU's model name (/proc/cpuinfo), or "unknown": printed beside every
// timing, since absolute times do not carry over between machines.
std::string cpu_model_name();

Command add_info_command(CLI::App& root);
Command add_convert_command(CLI::App& root);
Command add_positions_command(CLI::App& root);
// `bench` groups the speed measurements; each registers under it.
CLI::App& add_bench_group(CLI::App& root);
Command add_bench_parse_command(CLI::App& bench);
// Pose distance matrix (command_distance.cpp) and its benchmark.
Command add_distance_command(CLI::App& root);
Command add_bench_distance_command(CLI::App& bench);
Command add_bench_build_command(CLI::App& bench);
Command add_bench_quality_command(CLI::App& bench);

}  // namespace fg::cli
