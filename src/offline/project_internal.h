// What the files of the project code share (project_validate.cpp,
// project_read.cpp, project_write.cpp, frame_ref.cpp): field paths for
// messages, the global frame numbering, and the in-memory checks. Private to
// src/offline; the public side is fatgraph/offline/project.h.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/project.h"

namespace fg {

// Every global frame, and their count, must fit an int.
inline constexpr long long kMaxProjectFrames = std::numeric_limits<int>::max() - 1;

// An error about one field; the public functions add the file's name.
inline Error invalid(std::string message) { return Error{"", 0, std::move(message)}; }

// Field paths in messages: "graph.edges" + "from", "hubs" + [3].
inline std::string join_path(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}
inline std::string index_path(const std::string& where, std::size_t i) {
  return where + "[" + std::to_string(i) + "]";
}

// The global frame numbering of a project's clips (clip_first_frames).
struct ClipFrames {
  std::vector<int> first;  // clip_first_frames
  int total() const { return first.back(); }
  int clips() const { return static_cast<int>(first.size()) - 1; }
  int clip_of(int f) const {
    const auto it = std::upper_bound(first.begin(), first.end(), f);
    return static_cast<int>(it - first.begin()) - 1;
  }
};

// The checks of validate_project(), the error naming no file.
// `parameterization_read`: the file reader's verdict on the
// "parameterization" object, reported in place of the settings' own check
// (the typed settings cannot hold what a bad file said).
Status check_project(const Project& p, const Status& parameterization_read = Ok{});

// The folder clip paths are relative to: that of the real file, so that a
// project reached through a symlink finds its clips beside its target.
std::filesystem::path project_folder(const std::string& path);

}  // namespace fg
