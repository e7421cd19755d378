#include "blender_export.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <system_error>

namespace fg::test {

namespace fs = std::filesystem;

namespace {

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string blender_program() {
  if (const char* env = std::getenv("FATGRAPH_BLENDER"); env && *env)
    return fs::exists(env) ? std::string(env) : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "blender";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

Result<std::vector<std::string>> blender_export(const std::string& bvh, double metres_per_unit,
                                                const std::vector<std::string>& outputs) {
  const std::string blender = blender_program();
  if (blender.empty()) return Error{bvh, 0, "no Blender to export with"};
  const fs::path script = fs::path(FATGRAPH_SOURCE_DIR) / "scripts" / "blender_convert.py";
  std::error_code ec;
  const std::string key_text = file_text(script) + "\n" + fs::absolute(bvh).string() + "\n" +
                               std::to_string(fs::file_size(bvh, ec)) + "\n" +
                               std::to_string(fs::last_write_time(bvh, ec).time_since_epoch().count()) +
                               "\n" + std::to_string(metres_per_unit);
  char key[32];
  std::snprintf(key, sizeof key, "%016zx", std::hash<std::string>{}(key_text));
  const char* cache_env = std::getenv("FATGRAPH_BLENDER_CACHE");
  const fs::path cache = cache_env && *cache_env
                             ? fs::path(cache_env)
                             : fs::temp_directory_path() / ("fatgraph-blender-" + std::to_string(getuid()));
  const fs::path folder = cache / (fs::path(bvh).stem().string() + "-" + key);

  std::vector<std::string> paths;
  bool all_there = true;
  for (const std::string& o : outputs) {
    paths.push_back((folder / o).string());
    all_there = all_there && fs::is_regular_file(folder / o, ec);
  }
  if (all_there) return paths;

  // Exported into a folder of this process, then moved into place whole, so
  // that a test running beside this one never sees half a file.
  const fs::path work = cache / (folder.filename().string() + ".tmp" + std::to_string(getpid()));
  fs::remove_all(work, ec);
  fs::create_directories(work, ec);
  if (ec) return Error{work.string(), 0, "cannot make the folder for Blender's exports: " + ec.message()};
  char unit[64];
  std::snprintf(unit, sizeof unit, "%.17g", metres_per_unit);
  std::string command = quoted(blender) + " -b --factory-startup --python " + quoted(script.string()) +
                        " -- " + quoted(fs::absolute(bvh).string()) + " " + unit;
  for (const std::string& o : outputs) command += " " + quoted((work / o).string());
  const fs::path log = work / "blender.log";
  command += " >" + quoted(log.string()) + " 2>&1";
  const int rc = std::system(command.c_str());
  for (const std::string& o : outputs)
    if (rc != 0 || !fs::is_regular_file(work / o, ec)) {
      const std::string text = file_text(log);
      fs::remove_all(work, ec);
      return Error{bvh, 0,
                   "Blender did not export " + o + " (exit " + std::to_string(rc) + "): " +
                       text.substr(text.size() > 2000 ? text.size() - 2000 : 0)};
    }
  fs::remove(log, ec);
  fs::create_directories(folder, ec);
  for (const std::string& o : outputs) {
    fs::rename(work / o, folder / o, ec);  // a concurrent export may have won: same bytes
    ec.clear();
  }
  fs::remove_all(work, ec);
  for (const std::string& p : paths)
    if (!fs::is_regular_file(p, ec)) return Error{p, 0, "missing after Blender's export"};
  return paths;
}

}  // namespace fg::test
