// Import settings shared by the tests that read real clips.
#pragma once

#include "fatgraph/io/import.h"

namespace fg::test {

// Import options that resample to `fps` (the tests' working rate).
inline ImportOptions import_at_fps(double fps) {
  ImportOptions o;
  o.fps = fps;
  return o;
}

}  // namespace fg::test
