// Node names unique across a written file, so that readers keying joints by
// name (ours, Blender's) find each one: a name already taken gets "_2",
// "_3"... (the glTF and FBX writers).
#pragma once

#include <string>
#include <unordered_set>

namespace fg {

class UniqueNames {
 public:
  // `wanted`, or the first of wanted_2, wanted_3... not taken yet.
  std::string take(const std::string& wanted) {
    std::string name = wanted;
    for (int k = 2; used_.count(name); ++k) name = wanted + "_" + std::to_string(k);
    used_.insert(name);
    return name;
  }

 private:
  std::unordered_set<std::string> used_;
};

}  // namespace fg
