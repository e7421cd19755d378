#include "fatgraph/offline/feet.h"

#include <cctype>
#include <string>

namespace fg {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

FeetEndSites find_feet(const Skeleton& sk) {
  FeetEndSites feet;
  for (std::size_t s = 0; s < sk.end_sites.size(); ++s) {
    // Walk up from the end site's joint a few bones: a toe's end site hangs
    // from the toe, whose parent is the foot.
    bool is_foot = false;
    std::string side_name;
    for (int j = sk.end_sites[s].joint, up = 0; j >= 0 && up < 3;
         j = sk.parents[static_cast<std::size_t>(j)], ++up) {
      const std::string n = lower(sk.names[static_cast<std::size_t>(j)]);
      if (n.find("foot") != std::string::npos || n.find("toe") != std::string::npos ||
          n.find("ankle") != std::string::npos) {
        is_foot = true;
        side_name = n;
        break;
      }
    }
    if (!is_foot) continue;
    if (side_name.rfind("left", 0) == 0 || side_name.rfind("l", 0) == 0)
      feet.left.push_back(static_cast<int>(s));
    else if (side_name.rfind("right", 0) == 0 || side_name.rfind("r", 0) == 0)
      feet.right.push_back(static_cast<int>(s));
  }
  return feet;
}

}  // namespace fg
