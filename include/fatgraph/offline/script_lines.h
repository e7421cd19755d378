// The line format that `fatgraph synth` scripts and the viewer's scripts
// share: one event per line, '#' starts a comment to the end of the line,
// words are separated by white space, blank lines are skipped.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fg {

struct ScriptLine {
  int line = 0;  // 1-based, for error messages
  std::vector<std::string> words;
};

// The lines of `text` that hold a word, with their numbers, in order.
std::vector<ScriptLine> script_lines(std::string_view text);

}  // namespace fg
