#include "fatgraph/offline/script_lines.h"

#include <algorithm>
#include <sstream>

namespace fg {

std::vector<ScriptLine> script_lines(std::string_view text) {
  std::vector<ScriptLine> lines;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream in(line);
    ScriptLine out{line_no, {}};
    for (std::string w; in >> w;) out.words.push_back(std::move(w));
    if (!out.words.empty()) lines.push_back(std::move(out));
  }
  return lines;
}

}  // namespace fg
