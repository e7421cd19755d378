// Scene files made at test time by a real exporter: Blender converts a BVH
// (scripts/blender_convert.py) into FBX and glTF, so that the scene reader
// is checked against what users' tools write, not against files we wrote.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg::test {

// Blender's program (env FATGRAPH_BLENDER, else `blender` on the PATH), or
// the empty string when there is none.
std::string blender_program();

// `bvh` (whose unit is `metres_per_unit`) exported by Blender as each of
// `outputs`, names whose endings pick the export (blender_convert.py:
// "a.fbx", "a-zup.fbx", "a-m.fbx", "a.glb", "a.gltf"). The files are kept in
// a cache folder (env FATGRAPH_BLENDER_CACHE, else the system's temporary
// folder) keyed by the BVH's path, size and time and by the script, so that
// the second test configuration of a run does not export again. Returns the
// files' paths in the order asked, or Blender's failure.
Result<std::vector<std::string>> blender_export(const std::string& bvh, double metres_per_unit,
                                                const std::vector<std::string>& outputs);

}  // namespace fg::test

// Skips the current test when Blender is not installed.
#define FG_REQUIRE_BLENDER()                                                                  \
  do {                                                                                        \
    if (::fg::test::blender_program().empty())                                                \
      GTEST_SKIP() << "no Blender (blender -b) on this machine, which makes the FBX and glTF " \
                      "test files: skipping (scripts/setup installs it)";                     \
  } while (0)
