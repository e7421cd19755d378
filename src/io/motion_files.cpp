#include "fatgraph/io/motion_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "fatgraph/io/scene_reader.h"

namespace fg {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string lower_extension(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

// A scene file as one input, or one input per take when it holds several.
void add_scene_takes(const std::string& file, std::vector<std::string>& out) {
  auto takes = list_scene_takes(file);
  if (!takes || takes->size() < 2) {
    out.push_back(file);  // read (and refused, if it must be) as it is
    return;
  }
  for (const std::string& take : *takes) out.push_back(file + ":" + take);
}

}  // namespace

bool has_scene_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".fbx" || ext == ".gltf" || ext == ".glb" || ext == ".dae";
}

bool has_motion_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".bvh" || ext == ".amc" || has_scene_extension(path);
}

MotionInput split_motion_input(const std::string& input) {
  const std::string low = lower(input);
  std::size_t best = std::string::npos;
  for (const char* ext : {".fbx:", ".gltf:", ".glb:", ".dae:"}) {
    const std::size_t at = low.find(ext);
    if (at != std::string::npos && (best == std::string::npos || at < best))
      best = at + std::string_view(ext).size() - 1;
  }
  if (best == std::string::npos) return {input, {}};
  return {input.substr(0, best), input.substr(best + 1)};
}

std::string motion_input_name(const std::string& input) {
  const MotionInput in = split_motion_input(input);
  const std::string stem = std::filesystem::path(in.file).stem().string();
  return in.take.empty() ? stem : stem + ":" + in.take;
}

std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(in, ec)) {
      if (has_scene_extension(in) && std::filesystem::is_regular_file(in, ec))
        add_scene_takes(in, files);
      else
        files.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    // Error codes throughout: an unreadable entry is skipped, never thrown.
    for (auto it = std::filesystem::directory_iterator(in, ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
      std::error_code file_ec;
      if (it->is_regular_file(file_ec) && has_motion_extension(it->path().string()))
        found.push_back(it->path().string());
    }
    std::sort(found.begin(), found.end());
    for (const std::string& f : found) {
      if (has_scene_extension(f))
        add_scene_takes(f, files);
      else
        files.push_back(f);
    }
  }
  return files;
}

Result<std::vector<std::string>> motion_files_of(const std::vector<std::string>& inputs) {
  if (inputs.empty())
    return Error{"", 0, "no motion files given", ErrorCode::kInvalidArgument, "files"};
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    const std::vector<std::string> found = expand_motion_inputs({in});
    std::error_code ec;
    if (found.empty() && std::filesystem::is_directory(in, ec))
      return Error{in, 0, "no motion files (.bvh, .amc, .fbx, .gltf, .glb, .dae) in this folder", ErrorCode::kNotFound};
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace fg
