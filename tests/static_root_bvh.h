// Test files with a static root above the body, as some exporters write
// them: made on the fly from a real clip, into a temporary folder, so the
// shared mocap is never copied or changed.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "fatgraph/io/import.h"

namespace fg::test {

// The BVH text `bvh` with a new ROOT "StaticOrigin" (OFFSET 0 0 0, CHANNELS
// 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation) wrapped
// around the file's root, which becomes its only child with its channels
// unchanged; every frame line gets `root_values` (the new root's six values,
// the same in every frame) in front.
inline std::string add_static_root(const std::string& bvh, const std::string& root_values) {
  std::istringstream in(bvh);
  std::ostringstream out;
  std::string line;
  bool in_motion = false, frames_started = false;
  while (std::getline(in, line)) {
    const std::size_t text = line.find_first_not_of(" \t\r");
    const std::string word = text == std::string::npos ? "" : line.substr(text);
    if (!in_motion && word.rfind("ROOT", 0) == 0) {
      out << "ROOT StaticOrigin\n{\n  OFFSET 0 0 0\n"
          << "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
          << "JOINT" << word.substr(4) << "\n";
      continue;
    }
    if (!in_motion && word.rfind("MOTION", 0) == 0) {
      out << "}\n" << line << "\n";
      in_motion = true;
      continue;
    }
    if (in_motion && word.rfind("Frame Time", 0) == 0) {
      out << line << "\n";
      frames_started = true;
      continue;
    }
    if (frames_started && !word.empty()) {
      out << root_values << " " << line << "\n";
      continue;
    }
    out << line << "\n";
  }
  return out.str();
}

// Imports `source` (a BVH file) with a static root added as above: the text
// goes to a file of its own in the system's temporary folder, which is
// removed once read. Fails the test (and returns an error) when the source
// cannot be read.
inline Result<ImportedMotion> import_with_static_root(const std::string& source,
                                                      const std::string& root_values,
                                                      const ImportOptions& options) {
  std::ifstream in(source, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << "cannot read " << source;
    return Error{source, 0, "cannot read"};
  }
  std::stringstream text;
  text << in.rdbuf();
  // A random name: tests (and other checkouts' tests) run in parallel.
  std::random_device random;
  const auto path =
      std::filesystem::temp_directory_path() / ("fatgraph_static_root_" + std::to_string(random()) +
                                                "_" + std::to_string(random()) + ".bvh");
  {
    std::ofstream out(path, std::ios::binary);
    out << add_static_root(text.str(), root_values);
    if (!out) ADD_FAILURE() << "cannot write " << path;
  }
  auto imported = import_motion(path.string(), options);
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  return imported;
}

}  // namespace fg::test
