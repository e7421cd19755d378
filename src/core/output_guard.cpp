#include "fatgraph/core/output_guard.h"

#include <sys/stat.h>

namespace fg {

bool is_same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  // stat follows symlinks; equal device and inode is one file, whatever the
  // spelling, link or hard link (std::filesystem::equivalent's test).
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

Status check_output_is_no_input(const std::string& output, const std::vector<std::string>& inputs) {
  for (const std::string& input : inputs)
    if (is_same_file(output, input))
      return Error{output, 0,
                   "is the input '" + input + "' (the same file); refusing to write over it"};
  return Ok{};
}

}  // namespace fg
