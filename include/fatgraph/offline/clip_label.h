// How a picture names a clip: its name (e.g. the file's stem) and its length
// in frames at the working rate. Pictures of the whole corpus take one per
// clip, in corpus order (clips back to back, as PoseFeatures numbers frames).
#pragma once

#include <string>

namespace fg {

struct ClipLabel {
  std::string name;
  int frames = 0;
};

}  // namespace fg
