// A joint-name map: which joint of the character skeleton a clip's joint
// is, for clips whose exporter names joints differently.
//
// Text, one pair per line: `clip_name character_name`, separated by spaces
// or tabs; `#` starts a comment that runs to the end of the line; blank
// lines are ignored. A clip name may appear once, and so may a character
// name (two clip joints cannot both be one character joint).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

struct JointMapEntry {
  std::string clip_name;
  std::string character_name;
  int line = 0;  // where it was read (0 when not from a file)
};

struct JointMap {
  std::string file;  // where it was read, for messages
  std::vector<JointMapEntry> entries;

  bool empty() const { return entries.empty(); }
  // The character's name for a clip joint named `clip_name`: the mapped
  // name, else the name itself.
  std::string_view rename(std::string_view clip_name) const;
};

// Reads a map from text; errors name `file` and the line.
Result<JointMap> parse_joint_map(std::string_view text, const std::string& file);

// Reads a map file (at most 1 MB).
Result<JointMap> read_joint_map(const std::string& path);

// Checks the map's entries themselves: non-empty names without spaces,
// each clip name and each character name at most once. Errors name the file
// and line of the entry (for maps read from a file) or the entry.
Status validate_joint_map(const JointMap& map);

}  // namespace fg
