// libFuzzer entry: any bytes given to the project loader must give a Project
// or an Error, never a crash, hang or huge allocation; a project that loads
// must save and load again.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fatgraph/offline/project.h"

namespace {

namespace fs = std::filesystem;

// A folder of this process with the clip files projects may name.
const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("fg_fuzz_project_" + std::to_string(::getpid()));
    fs::create_directories(d / "clips");
    for (const char* name : {"a.bvh", "b.bvh", "clips/c.amc", "clips/c.asf"})
      std::ofstream(d / name) << "placeholder";
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = (folder() / "fuzz.fgproj").string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto project = fg::load_project(path);
  if (!project) {
    if (project.error().message.empty()) std::abort();
    return 0;
  }
  const std::string again = (folder() / "again.fgproj").string();
  if (auto saved = fg::save_project(again, *project); !saved) {
    std::fprintf(stderr, "a loaded project does not save: %s\n", saved.error().to_string().c_str());
    std::abort();
  }
  if (auto reloaded = fg::load_project(again); !reloaded) {
    std::fprintf(stderr, "a saved project does not load: %s\n",
                 reloaded.error().to_string().c_str());
    std::abort();
  }
  return 0;
}
