// Progress on a terminal and per-stage timing, shared by every command that
// can run longer than a second. Library code reports progress through
// callbacks (a fraction, or a stage name and a fraction); this draws them.
#pragma once

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace fg::cli {

// Times named stages and, when stderr is a terminal and not `quiet`, redraws
// one line on stderr: "stage [#####.....]  42%  3.1 s  1234 frames/s".
class StageReporter {
 public:
  explicit StageReporter(bool quiet);
  ~StageReporter();
  StageReporter(const StageReporter&) = delete;
  StageReporter& operator=(const StageReporter&) = delete;

  // Stage `name` is `fraction` done (0 starts it, which ends the stage
  // before). `items` is the size of the stage in `unit`s, for the rate; 0
  // shows percent per second.
  void update(std::string_view name, double fraction, double items = 0.0,
              const char* unit = nullptr);
  // Ends the current stage (the bar's line is finished).
  void finish();
  // A fraction callback for one stage, or a stage callback for a library call.
  std::function<void(double)> stage(std::string_view name, double items = 0.0,
                                    const char* unit = nullptr);
  std::function<void(std::string_view, double)> stages();

  // Seconds per stage (a stage run twice adds up), keyed by the stage name with
  // spaces as underscores and in lower case ("matrix_and_match_search").
  nlohmann::json stage_seconds() const;
  double seconds(std::string_view name) const;

 private:
  using Clock = std::chrono::steady_clock;
  void draw(double fraction);
  bool draw_;
  std::string current_;
  double items_ = 0.0;
  const char* unit_ = nullptr;
  Clock::time_point started_{};
  Clock::time_point last_draw_{};
  std::vector<std::pair<std::string, double>> done_;
};

// A progress callback for one stage that draws the bar (and times nothing
// anyone reads), or an empty one when `quiet` or stderr is not a terminal.
std::function<void(double)> terminal_progress(const char* what, bool quiet);

}  // namespace fg::cli
