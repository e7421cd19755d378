#include "fatgraph/io/joint_map.h"

#include <map>

#include "text_scanner.h"

namespace fg {

namespace {

constexpr std::uint64_t kMaxJointMapBytes = 1ull << 20;

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

Error entry_error(const JointMap& map, const JointMapEntry& e, std::size_t index,
                  const std::string& message) {
  if (e.line > 0) return Error{map.file, e.line, message};
  return Error{map.file, 0, "entry " + std::to_string(index) + ": " + message};
}

}  // namespace

std::string_view JointMap::rename(std::string_view clip_name) const {
  for (const JointMapEntry& e : entries)
    if (e.clip_name == clip_name) return e.character_name;
  return clip_name;
}

Result<JointMap> parse_joint_map(std::string_view text, const std::string& file) {
  JointMap map;
  map.file = file;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    ++line_number;
    pos = end + 1;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    const std::vector<std::string_view> words = words_of(line);
    if (words.empty()) continue;
    if (words.size() != 2)
      return Error{file, line_number,
                   "expected two joint names (the clip's name, then the character's), found " +
                       std::to_string(words.size())};
    map.entries.push_back({std::string(words[0]), std::string(words[1]), line_number});
  }
  if (Status s = validate_joint_map(map); !s) return s.error();
  return map;
}

Result<JointMap> read_joint_map(const std::string& path) {
  Result<std::string> text = detail::read_text_file(path, kMaxJointMapBytes);
  if (!text) return text.error();
  return parse_joint_map(*text, path);
}

Status validate_joint_map(const JointMap& map) {
  std::map<std::string, std::size_t> clip_seen, character_seen;
  for (std::size_t i = 0; i < map.entries.size(); ++i) {
    const JointMapEntry& e = map.entries[i];
    for (const std::string* name : {&e.clip_name, &e.character_name})
      if (name->empty() || words_of(*name).size() != 1 || *name != words_of(*name)[0])
        return entry_error(map, e, i, "a joint name must be one word, got '" + *name + "'");
    auto where = [&](std::size_t k) {
      const JointMapEntry& o = map.entries[k];
      return o.line > 0 ? "line " + std::to_string(o.line) : "entry " + std::to_string(k);
    };
    if (auto [it, fresh] = clip_seen.emplace(e.clip_name, i); !fresh)
      return entry_error(
          map, e, i, "clip joint '" + e.clip_name + "' is already mapped on " + where(it->second));
    if (auto [it, fresh] = character_seen.emplace(e.character_name, i); !fresh)
      return entry_error(map, e, i,
                         "character joint '" + e.character_name + "' is already the name of '" +
                             map.entries[it->second].clip_name + "' on " + where(it->second));
  }
  return Ok{};
}

}  // namespace fg
