// Refusing to write an output over one of the inputs of the same run: the
// one check every command and the viewer make before they write (issue 20).
// A path is compared by identity (device and inode, symlinks followed), so
// another spelling, a symlink or a hard link to an input is caught too.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

// Whether `a` and `b` both exist and are the same file (same device and
// inode after following symlinks). False when either does not exist.
bool is_same_file(const std::string& a, const std::string& b);

// An error naming `output` and the input it is, when `output` is one of
// `inputs` (is_same_file; empty paths are skipped); Ok otherwise. An output
// that does not exist yet is none of the inputs.
Status check_output_is_no_input(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace fg
