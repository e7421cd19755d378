// Which files a list of motion inputs means: the tools and the viewer take
// folders as well as files wherever a corpus is expected.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

// Whether `path` ends in an extension the readers take (.bvh or .amc, in
// any case). Says nothing about the contents.
bool has_motion_extension(const std::string& path);

// The inputs with every folder replaced by the motion files directly inside
// it (has_motion_extension, regular files), sorted; anything else is kept as
// given, so that a missing or unreadable file fails later, when it is read,
// with its own name. An unreadable folder entry is skipped. Never throws.
std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& inputs);

// The same, for a corpus a user named: a folder that holds no motion file
// is an error naming it (kNotFound), and so is a list that names nothing
// (kInvalidArgument, field "files").
Result<std::vector<std::string>> motion_files_of(const std::vector<std::string>& inputs);

}  // namespace fg
