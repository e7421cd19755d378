// `fatgraph bench quality [FOLDER...]`: the motion-quality regression bench
// over real corpora (issue 17), in the spirit of ACL's regression tools.
// Each corpus is built (run_build, as `fatgraph build`), saved, compiled
// (as `fatgraph compile`), then measured by measure_corpus_quality
// (corpus_quality.h has every definition) and by the run-time cost at 8
// weights against a same-run copy+FK baseline. One table row per corpus,
// one picture per corpus, and --json.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "command_build.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/corpus_quality.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/script_lines.h"
#include "quality_corpora.h"
#include "runtime_cost.h"

namespace fg::cli {

namespace {

namespace fs = std::filesystem;

struct CorpusRow {
  std::string name;    // the table's folder (relative to the mocap root), or as given
  std::string folder;  // where the files are
  std::string profile = "general";
  std::optional<double> pose_threshold, edge_threshold;  // unset: the profile's
  bool mirror = false;                                   // build --mirror
};

bool parse_positive(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && std::isfinite(value) && value > 0.0 &&
         value <= 100.0 && text.find_first_of("xXnN") == std::string::npos;
}

// The table of quality_corpora.h; errors name its line.
Result<std::vector<CorpusRow>> corpus_table() {
  std::vector<CorpusRow> rows;
  for (const ScriptLine& line : script_lines(kQualityCorpora)) {
    auto fail = [&](const std::string& m) -> Result<std::vector<CorpusRow>> {
      return Error{std::string(kQualityCorporaFile), line.line, m};
    };
    CorpusRow row;
    row.folder = row.name = line.words[0];
    for (std::size_t i = 1; i < line.words.size(); i += 2) {
      const std::string& key = line.words[i];
      if (key == "--mirror") {  // a flag: no value
        row.mirror = true;
        --i;
        continue;
      }
      if (i + 1 >= line.words.size()) return fail("expected a value after '" + key + "'");
      const std::string& value = line.words[i + 1];
      if (key == "--profile") {
        row.profile = value;
      } else if (key == "--pose-threshold" || key == "--edge-threshold") {
        double v = 0.0;
        if (!parse_positive(value, v))
          return fail("expected a positive number after '" + key + "', got '" + value + "'");
        (key == "--pose-threshold" ? row.pose_threshold : row.edge_threshold) = v;
      } else {
        return fail("unknown option '" + key +
                    "' (expected --profile, --pose-threshold, --edge-threshold or --mirror)");
      }
    }
    rows.push_back(row);
  }
  return rows;
}

std::string slug(const std::string& folder) {
  std::string s;
  for (char c : folder) s += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  while (!s.empty() && s.front() == '_') s.erase(s.begin());
  return s;
}

struct CorpusResult {
  std::string name;
  bool ok = false;
  std::string error;
  int clips = 0, hubs = 0;
  CorpusQuality quality;
  double ns_per_char_frame = 0.0, baseline_ns = 0.0, mean_weights = 0.0;
  double cost_ratio() const { return baseline_ns > 0.0 ? ns_per_char_frame / baseline_ns : 0.0; }
  double build_s = 0.0, measure_s = 0.0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json result_json(const CorpusResult& r) {
  nlohmann::json j{{"corpus", r.name}, {"ok", r.ok}};
  if (!r.ok) {
    j["error"] = r.error;
    return j;
  }
  const CorpusQuality& q = r.quality;
  j["clips"] = r.clips;
  j["hubs"] = r.hubs;
  j["fat_edges"] = nlohmann::json::array();
  for (const FatEdgeShape& s : q.fat_edges)
    j["fat_edges"].push_back({{"members", s.members},
                              {"shortest_s", s.shortest_s},
                              {"longest_s", s.longest_s},
                              {"length_ratio", s.length_ratio()}});
  const TakeRanges& t = q.takes;
  j["takes"] = {{"count", t.takes},
                {"seconds", t.seconds},
                {"height_m", t.height},
                {"root_speed_mean", t.root_speed_mean},
                {"root_speed_fastest", t.root_speed_fastest},
                {"rotation_step_p999", t.rotation_step_p999},
                {"rotation_step_max", t.rotation_step_max},
                {"angular_acceleration_p99", t.angular_acceleration_p99},
                {"foot_skating", t.foot_skating},
                {"knee_step_p999", t.knee_step_p999},
                {"knee_step_max", t.knee_step_max}};
  const SynthesisRanges& s = q.synthesis;
  j["synthesis"] = {
      {"seconds", s.seconds},
      {"segments", s.segments},
      {"segments_within_bounds", s.within_bounds},
      {"share_within_bounds", s.segments ? static_cast<double>(s.within_bounds) / s.segments : 0.0},
      {"shortest_duration_over_shortest_member", s.shortest_ratio},
      {"longest_duration_over_longest_member", s.longest_ratio},
      {"root_speed_mean", s.root_speed_mean},
      {"rotation_step_max", s.rotation_step_max},
      {"hub_angular_acceleration", s.hub_angular_acceleration},
      {"foot_skating", s.foot_skating},
      {"foot_skating_locking_switched", s.foot_skating_other},
      {"knee_step_max", s.knee_step_max},
      {"knee_step_max_locking_switched", s.knee_step_max_other}};
  for (const auto& [key, f] :
       {std::pair<const char*, const TargetFollowing&>{"targets", q.targets},
        std::pair<const char*, const TargetFollowing&>{"targets_right", q.targets_right}}) {
    j[key] = {{"measured", f.measured}};
    if (f.measured)
      j[key].update({{"count", f.targets},
                     {"step_m", f.step_m},
                     {"turn_needed_deg", f.turn_needed_deg},
                     {"turn_most_deg", f.turn_most_deg},
                     {"target_mean", f.target_mean},
                     {"target_p95", f.target_p95},
                     {"prediction_mean", f.prediction_mean},
                     {"prediction_p95", f.prediction_p95}});
    else
      j[key]["why_not"] = f.why_not;
  }
  j["cost"] = {{"ns_per_char_frame", r.ns_per_char_frame},
               {"baseline_copy_fk_ns", r.baseline_ns},
               {"ratio_to_baseline", r.cost_ratio()},
               {"mean_nonzero_weights", r.mean_weights}};
  j["build_s"] = r.build_s;
  j["measure_s"] = r.measure_s;
  return j;
}

// a / b, or 0 when b is not positive (takes that stand still, no contacts).
double ratio(double a, double b) { return b > 0.0 ? a / b : 0.0; }

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

// The Markdown table of docs/quality.md.
void print_table(const std::vector<CorpusResult>& results, double reference_cost) {
  std::cout << "| corpus | hubs / fat edges | largest: members, longest/shortest | worst "
               "longest/shortest | segments in bounds | root speed / takes' mean, / fastest | "
               "rotation step: synth vs takes' p99.9, max (rad) | hub ang. acc. / takes' p99 | "
               "skating / takes': as run, locking switched | knee step: synth vs takes' p99.9, max "
               "(rad) | targets, circle left / right: mean, p95 (% height) | prediction: mean, p95 "
               "(left / right) | cost / "
               "copy+FK (vs first row) |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CorpusResult& r : results) {
    if (!r.ok) {
      std::cout << "| " << r.name << " | failed: " << r.error << " | | | | | | | | | | | |\n";
      continue;
    }
    const CorpusQuality& q = r.quality;
    std::size_t largest = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < q.fat_edges.size(); ++k) {
      if (q.fat_edges[k].members > q.fat_edges[largest].members) largest = k;
      if (q.fat_edges[k].members > 1) worst = std::max(worst, q.fat_edges[k].length_ratio());
    }
    const SynthesisRanges& s = q.synthesis;
    const TakeRanges& t = q.takes;
    std::cout << "| " << r.name << " | " << r.hubs << " / " << q.fat_edges.size() << " | "
              << q.fat_edges[largest].members << ", "
              << fixed(q.fat_edges[largest].length_ratio(), 2) << " | " << fixed(worst, 2) << " | "
              << fixed(s.segments ? 100.0 * s.within_bounds / s.segments : 0.0, 1) << "% of "
              << s.segments << " | " << fixed(ratio(s.root_speed_mean, t.root_speed_mean), 2)
              << ", " << fixed(ratio(s.root_speed_mean, t.root_speed_fastest), 2) << " | "
              << fixed(s.rotation_step_max, 2) << " vs " << fixed(t.rotation_step_p999, 2) << ", "
              << fixed(t.rotation_step_max, 2) << " | "
              << fixed(ratio(s.hub_angular_acceleration, t.angular_acceleration_p99), 2) << " | "
              << fixed(ratio(s.foot_skating, t.foot_skating), 2) << ", "
              << fixed(ratio(s.foot_skating_other, t.foot_skating), 2) << " | "
              << fixed(s.knee_step_max, 3) << " vs " << fixed(t.knee_step_p999, 3) << ", "
              << fixed(t.knee_step_max, 3) << " | ";
    const auto aimed = [](const TargetFollowing& f) {
      return fixed(100.0 * f.target_mean, 1) + ", " + fixed(100.0 * f.target_p95, 1) + " (" +
             std::to_string(f.targets) +
             (f.turn_most_deg < 1.5 * f.turn_needed_deg
                  ? "; " + fixed(f.turn_needed_deg, 0) + "° a step asked, members turn ≤ " +
                        fixed(f.turn_most_deg, 0) + "°"
                  : std::string()) +
             ")";
    };
    const auto predicted = [](const TargetFollowing& f) {
      return fixed(100.0 * f.prediction_mean, 2) + ", " + fixed(100.0 * f.prediction_p95, 2);
    };
    if (q.targets.measured && q.targets_right.measured)
      std::cout << aimed(q.targets) << " / " << aimed(q.targets_right) << " | "
                << predicted(q.targets) << " / " << predicted(q.targets_right) << " | ";
    else if (q.targets.measured)
      std::cout << aimed(q.targets) << " / n/a | " << predicted(q.targets) << " / n/a | ";
    else
      std::cout << "n/a | n/a | ";
    std::cout << fixed(r.cost_ratio(), 2) << " (" << fixed(ratio(r.cost_ratio(), reference_cost), 2)
              << ") |\n";
  }
}

}  // namespace

Command add_bench_quality_command(CLI::App& bench) {
  struct Args {
    std::vector<std::string> folders;
    double seconds = 60.0;
    int seeds = 3;
    std::string out = "out/quality";
    std::string mocap;
    bool json = false, quiet = false;
    int threads = 0;
    float halflife = rt::CharacterOptions{}.inertialization_halflife;
    float offset_acceleration = rt::CharacterOptions{}.inertialization_acceleration;
    std::string timing = "durations";
    bool no_foot_locking = false;
    bool no_foot_anchor = false;
    bool no_offset_step_bound = false;
    bool mirror = false;
    bool mirror_hubs = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = bench.add_subcommand(
      "quality",
      "Motion quality on every corpus: segment timing, root speed, pops, foot skating, targets, "
      "cost");
  app->add_option("folders", args->folders,
                  "Corpus folders (default: the table's, under the mocap folder)");
  app->add_option("--seconds", args->seconds, "Seconds synthesized per seed (default 60)")
      ->check(positive_number(3600.0, "a length in seconds"));
  app->add_option("--seeds", args->seeds, "Seeds of random weights at hubs (default 3)")
      ->check(count_in(1, 100));
  app->add_option("--out", args->out, "Folder for the pictures (default out/quality)");
  app->add_option("--mocap", args->mocap,
                  "Capture folder (default: FATGRAPH_MOCAP_DIR, else ../shared/mocap)");
  app->add_option("--halflife", args->halflife,
                  "Inertialization half-life in seconds at hubs (default 0.07; 0 = off)")
      ->check(number_in(0.0, 10.0, "a half-life in seconds"));
  app->add_option("--offset-acceleration", args->offset_acceleration,
                  "How hard a hub's offset may start to turn a joint, in multiples of the asset's "
                  "p99 angular acceleration; past it the joint's half-life grows, up to 4x "
                  "(default 1.5; 0 = one half-life for every joint)")
      ->check(number_in(0.0, 1000.0, "a multiple of the asset's p99 angular acceleration"));
  app->add_option("--timing", args->timing,
                  "How blends advance: 'durations' (the default: the members' mean duration) or "
                  "'paper' (Eq. (2) as printed), to compare them")
      ->check(CLI::IsMember({"durations", "paper"}));
  app->add_flag("--no-foot-locking", args->no_foot_locking,
                "Play with foot locking off (the skating column's second figure is then with it "
                "on)");
  app->add_flag("--no-foot-anchor", args->no_foot_anchor,
                "Let the root follow the blend alone at hubs (Character's anchor_feet_at_hubs "
                "off), to compare");
  app->add_flag("--no-offset-step-bound", args->no_offset_step_bound,
                "Let a hub's decaying offsets add to a joint's turn past the members' fastest "
                "(CharacterOptions::offset_steps_within_members off), to compare");
  app->add_flag("--mirror", args->mirror,
                "Build every corpus with the mirror image of each take added (build --mirror)");
  app->add_flag("--mirror-hubs", args->mirror_hubs,
                "With --mirror: every hub with its mirror image (build --mirror-hubs)")
      ->needs("--mirror");
  add_threads_option(*app, args->threads);
  app->add_flag("--json", args->json, "Print JSON");
  app->add_flag("--quiet", args->quiet, "No progress lines");
  return {
      app, [args]() -> int {
        auto table = corpus_table();
        if (!table) return fail(table.error());
        const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
        const fs::path mocap = !args->mocap.empty() ? fs::path(args->mocap)
                               : env                ? fs::path(env)
                                                    : fs::path("../shared/mocap");
        std::vector<CorpusRow> rows;
        if (args->folders.empty()) {
          std::error_code ec;
          if (!fs::is_directory(mocap, ec))
            return fail(mocap.string() +
                        ": no capture folder (give corpus folders, --mocap or FATGRAPH_MOCAP_DIR)");
          for (CorpusRow row : *table) {
            row.folder = (mocap / row.folder).string();
            rows.push_back(row);
          }
        } else {
          for (const std::string& f : args->folders) {
            CorpusRow row;
            for (const CorpusRow& t : *table) {
              const std::string trimmed = f.substr(0, f.find_last_not_of('/') + 1);
              const std::size_t n = t.folder.size();
              if (trimmed.size() >= n && trimmed.compare(trimmed.size() - n, n, t.folder) == 0 &&
                  (trimmed.size() == n || trimmed[trimmed.size() - n - 1] == '/'))
                row = t;
            }
            if (row.name.empty()) row.name = f;
            row.folder = f;
            rows.push_back(row);
          }
        }
        std::error_code ec;
        fs::create_directories(args->out, ec);
        if (ec || !fs::is_directory(args->out))
          return fail(args->out + ": cannot create the folder" +
                      (ec ? ": " + ec.message() : std::string()));
        // A folder of this run's own (a user's folder of any name is never removed).
        const fs::path scratch =
            fs::path(args->out) / (".bench_quality_scratch_" + std::to_string(::getpid()));
        fs::create_directories(scratch, ec);
        if (ec) return fail(scratch.string() + ": cannot create the folder: " + ec.message());
        WorkerPool pool(args->threads);
        auto say = [&](const std::string& line) {
          if (!args->quiet && !args->json) std::cerr << "bench quality: " << line << std::endl;
        };
        std::vector<CorpusResult> results;
        for (const CorpusRow& row : rows) {
          CorpusResult r;
          r.name = row.name;
          const bool mirror = row.mirror || args->mirror;
          if (row.profile != "general" || mirror)
            r.name += " (" + std::string(row.profile != "general" ? row.profile : "") +
                      (row.profile != "general" && mirror ? ", " : "") +
                      (mirror ? (args->mirror_hubs ? "mirrored, mirrored hubs" : "mirrored") : "") +
                      ")";
          say(r.name + ": building");
          const auto t0 = std::chrono::steady_clock::now();
          BuildArgs request;
          request.files = expand_motion_inputs({row.folder});
          request.import.fps = 30.0;
          request.profile = row.profile;
          request.pose_threshold = row.pose_threshold;
          request.edge_threshold = row.edge_threshold;
          request.mirror = mirror;
          request.mirror_hubs = mirror && args->mirror_hubs;
          request.pool = &pool;
          auto run = [&]() -> Status {
            if (request.files.empty())
              return Error{row.folder, 0, "no motion files (.bvh, .amc, .fbx, .gltf, .glb, .dae)"};
            StageReporter reporter(args->quiet || args->json);
            auto built = run_build(request, reporter);
            if (!built) return built.error();
            r.clips = static_cast<int>(built->clips.size());
            const std::string project_path = (scratch / "corpus.fgproj").string();
            if (Status s = save_project(project_path, built->project); !s) return s;
            auto project = load_project(project_path);
            if (!project) return project.error();
            auto takes = import_project_clips(*project);
            if (!takes) return takes.error();
            auto features = build_project_features(*project, *takes);
            if (!features) return features.error();
            CompileOptions co;
            co.progress = terminal_progress("compile", args->quiet || args->json);
            auto asset = compile_project(*project, *takes, *features, co);
            if (!asset) return asset.error();
            r.hubs = static_cast<int>(asset->hubs().size());
            r.build_s = seconds_since(t0);
            say(r.name + ": measuring");
            const auto t1 = std::chrono::steady_clock::now();
            CorpusQualityOptions qo;
            qo.seconds = args->seconds;
            qo.seeds = args->seeds;
            qo.character.inertialization_halflife = args->halflife;
            qo.character.inertialization_acceleration = args->offset_acceleration;
            qo.character.timing = args->timing == "paper" ? rt::BlendTiming::kPaperEq2
                                                          : rt::BlendTiming::kMemberDurations;
            qo.character.foot_locking = !args->no_foot_locking;
            qo.character.anchor_feet_at_hubs = !args->no_foot_anchor;
            qo.character.offset_steps_within_members = !args->no_offset_step_bound;
            auto q =
                measure_corpus_quality(*asset, *takes, qo, scratch.string(),
                                       terminal_progress("measure", args->quiet || args->json));
            if (!q) return q.error();
            r.quality = std::move(*q);
            // The cost at 8 weights on one thread, against the same run's copy+FK.
            auto crowd = run_crowd(*asset, 200, 1, 2.0, 8, qo.character);
            if (!crowd) return crowd.error();
            r.ns_per_char_frame = crowd->seconds * 1e9 / static_cast<double>(crowd->char_frames);
            r.mean_weights = crowd->mean_weights;
            r.baseline_ns = run_copy_fk_baseline(*asset, 200, 2.0) * 1e9 /
                            static_cast<double>(crowd->char_frames);
            r.measure_s = seconds_since(t1);
            const std::string png =
                (fs::path(args->out) / (slug(r.name) + "_root_speed.png")).string();
            if (Status s = write_root_speed_picture(png, r.quality, r.name); !s) return s;
            say(r.name + ": " + png);
            return Ok{};
          };
          if (Status s = run(); !s) {
            r.error = s.error().message;
            if (!s.error().file.empty()) r.error = s.error().file + ": " + r.error;
            say(r.name + ": failed: " + r.error);
          } else {
            r.ok = true;
          }
          results.push_back(std::move(r));
        }
        fs::remove_all(scratch, ec);
        double reference_cost = 0.0;
        for (const CorpusResult& r : results)
          if (r.ok) {
            reference_cost = r.cost_ratio();
            break;
          }
        bool all_ok = true;
        for (const CorpusResult& r : results) all_ok = all_ok && r.ok;
        if (args->json) {
          nlohmann::json j{{"cpu", cpu_model_name()},
                           {"halflife_s", args->halflife},
                           {"offset_acceleration", args->offset_acceleration},
                           {"timing", args->timing},
                           {"seconds_per_seed", args->seconds},
                           {"foot_locking", !args->no_foot_locking},
                           {"foot_anchor", !args->no_foot_anchor},
                           {"offset_step_bound", !args->no_offset_step_bound},
                           {"seeds", args->seeds},
                           {"corpora", nlohmann::json::array()}};
          for (const CorpusResult& r : results) j["corpora"].push_back(result_json(r));
          print_json(j);
        } else {
          std::cout << "CPU: " << cpu_model_name() << "; " << args->seeds << " seeds x "
                    << args->seconds << " s per corpus; half-life " << args->halflife
                    << " s (offset acceleration " << args->offset_acceleration << "x)"
                    << "; timing " << args->timing << "; foot locking "
                    << (args->no_foot_locking ? "off" : "on") << "; feet anchored at hubs "
                    << (args->no_foot_anchor ? "no" : "yes") << "\n\n";
          print_table(results, reference_cost);
        }
        return all_ok ? 0 : 1;
      }};
}

}  // namespace fg::cli
