#include "fatgraph/io/motion_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

namespace fg {

bool has_motion_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bvh" || ext == ".amc";
}

std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(in, ec)) {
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
    files.insert(files.end(), found.begin(), found.end());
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
      return Error{in, 0, "no motion files (.bvh, .amc) in this folder", ErrorCode::kNotFound};
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace fg
