// Which files a list of motion inputs means: the tools and the viewer take
// folders as well as files wherever a corpus is expected.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

// Whether `path` ends in an extension the readers take (.bvh, .amc or a
// scene extension, in any case). Says nothing about the contents.
bool has_motion_extension(const std::string& path);

// Whether `path` ends in a scene extension, read through Assimp
// (scene_reader.h): .fbx, .gltf, .glb or .dae, in any case.
bool has_scene_extension(const std::string& path);

// A motion input as the tools name it: a file, or one take of a scene file
// of several as "FILE:TAKE" ("walks.fbx:Take 001"). The take follows the
// first ':' after a scene extension; anything else is all file.
struct MotionInput {
  std::string file;
  std::string take;  // empty: the file's only take (or not a scene file)
};
MotionInput split_motion_input(const std::string& input);

// The input's name in frame references, pictures and the asset: the file's
// stem, then ":TAKE" for a take named in the input.
std::string motion_input_name(const std::string& input);

// The inputs with every folder replaced by the motion files directly inside
// it (has_motion_extension, regular files), sorted; anything else is kept as
// given, so that a missing or unreadable file fails later, when it is read,
// with its own name. A scene file of several takes, given or found, becomes
// one "FILE:TAKE" input per take (the file is opened to list them). An
// unreadable folder entry is skipped. Never throws.
std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& inputs);

// The same, for a corpus a user named: a folder that holds no motion file
// is an error naming it (kNotFound), and so is a list that names nothing
// (kInvalidArgument, field "files").
Result<std::vector<std::string>> motion_files_of(const std::vector<std::string>& inputs);

}  // namespace fg
