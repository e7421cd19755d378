#include "progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>

namespace fg::cli {

namespace {

std::string json_key(std::string_view name) {
  std::string key;
  for (char c : name)
    key += c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

}  // namespace

// Only a person at a terminal wants a moving bar; logs do not.
StageReporter::StageReporter(bool quiet) : draw_(!quiet && isatty(STDERR_FILENO) != 0) {}

StageReporter::~StageReporter() { finish(); }

void StageReporter::update(std::string_view name, double fraction, double items, const char* unit) {
  if (name != current_) {
    finish();
    current_ = std::string(name);
    started_ = Clock::now();
    last_draw_ = {};
  }
  if (items > 0.0) {
    items_ = items;
    unit_ = unit;
  }
  draw(std::clamp(fraction, 0.0, 1.0));
}

void StageReporter::finish() {
  if (current_.empty()) return;
  const double s = std::chrono::duration<double>(Clock::now() - started_).count();
  done_.emplace_back(current_, s);
  if (draw_) {
    draw(1.0);
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }
  current_.clear();
  items_ = 0.0;
  unit_ = nullptr;
}

void StageReporter::draw(double fraction) {
  if (!draw_) return;
  const auto now = Clock::now();
  // At most 20 redraws a second: a terminal is slower than the callbacks.
  if (fraction < 1.0 && now - last_draw_ < std::chrono::milliseconds(50)) return;
  last_draw_ = now;
  const double s = std::chrono::duration<double>(now - started_).count();
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  char rate[64] = "";
  if (s > 0.0 && items_ > 0.0)
    std::snprintf(rate, sizeof rate, "  %.0f %s/s", fraction * items_ / s, unit_ ? unit_ : "");
  else if (s > 0.0)
    std::snprintf(rate, sizeof rate, "  %.1f %%/s", 100.0 * fraction / s);
  std::fprintf(stderr, "\r\033[K%s [%s] %3d%%  %.1f s%s", current_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100.0), s, rate);
  std::fflush(stderr);
}

std::function<void(double)> StageReporter::stage(std::string_view name, double items,
                                                 const char* unit) {
  return [this, name = std::string(name), items, unit](double x) { update(name, x, items, unit); };
}

std::function<void(std::string_view, double)> StageReporter::stages() {
  return [this](std::string_view name, double x) { update(name, x); };
}

nlohmann::json StageReporter::stage_seconds() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, s] : done_) {
    const std::string key = json_key(name);
    j[key] = j.contains(key) ? j[key].get<double>() + s : s;
  }
  return j;
}

double StageReporter::seconds(std::string_view name) const {
  double total = 0.0;
  for (const auto& [n, s] : done_)
    if (n == name) total += s;
  return total;
}

std::function<void(double)> terminal_progress(const char* what, bool quiet) {
  if (quiet || isatty(STDERR_FILENO) == 0) return {};
  auto reporter = std::make_shared<StageReporter>(false);
  return [reporter, name = std::string(what)](double x) {
    reporter->update(name, x);
    if (x >= 1.0) reporter->finish();
  };
}

}  // namespace fg::cli
