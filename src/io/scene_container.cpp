#include "scene_container.h"

#include <cstdint>
#include <vector>

#if FATGRAPH_IO_JSON
#include <nlohmann/json.hpp>
#endif

namespace fg {

namespace {

std::uint64_t little_endian(std::string_view bytes, std::size_t at, int size) {
  std::uint64_t v = 0;
  for (int k = size - 1; k >= 0; --k)
    v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(k)]);
  return v;
}

std::string at_byte(std::uint64_t at) { return " at byte " + std::to_string(at); }

// JSON nesting (RFC 8259): brackets outside strings, a backslash escaping
// the next character inside them.
std::string json_nesting_fault(std::string_view text, std::size_t offset) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxSceneNesting)
        return "its JSON nests deeper than " + std::to_string(kMaxSceneNesting) + " levels" +
               at_byte(offset + i);
    } else if ((c == '}' || c == ']') && depth > 0) {
      --depth;
    }
  }
  return {};
}

// The properties glTF 2.0 requires of what fatgraph reads (§5.1 accessor:
// componentType, count, type; §5.2 animation: channels, samplers; §5.4
// channel: sampler, target; §5.5 target: path; §5.6 sampler: input,
// output), and their indices in range. Assimp dereferences them unchecked:
// a channel without a target in a scene without nodes crashed it (found by
// fuzz_scene). JSON that does not parse is left to Assimp, which says where.
std::string gltf_required_fault(std::string_view text) {
#if FATGRAPH_IO_JSON
  const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return {};
  auto count = [&](const char* key) -> std::size_t {
    const auto it = doc.find(key);
    return it != doc.end() && it->is_array() ? it->size() : 0;
  };
  // "" when o[key] is an index below `size` (absent counts when optional).
  auto index_fault = [](const nlohmann::json& o, const char* key, std::size_t size, bool required,
                        const std::string& what) -> std::string {
    const auto it = o.find(key);
    if (it == o.end())
      return required ? what + " has no \"" + key + "\" (glTF 2.0 requires one)" : "";
    if (!it->is_number_unsigned() || it->get<std::uint64_t>() >= size)
      return what + "'s \"" + key + "\" is not an index below " + std::to_string(size);
    return {};
  };
  const std::size_t accessors = count("accessors"), nodes = count("nodes"),
                    views = count("bufferViews"), buffers = count("buffers");
  if (const auto it = doc.find("accessors"); it != doc.end() && it->is_array())
    for (std::size_t a = 0; a < it->size(); ++a) {
      const nlohmann::json& x = (*it)[a];
      const std::string what = "accessor " + std::to_string(a);
      if (!x.is_object()) return what + " is not an object";
      for (const char* key : {"componentType", "count"})
        if (!x.contains(key) || !x[key].is_number_unsigned())
          return what + " has no whole \"" + std::string(key) + "\" (glTF 2.0 requires one)";
      if (!x.contains("type") || !x["type"].is_string())
        return what + " has no \"type\" (glTF 2.0 requires one)";
      if (std::string f = index_fault(x, "bufferView", views, false, what); !f.empty()) return f;
    }
  if (const auto it = doc.find("bufferViews"); it != doc.end() && it->is_array())
    for (std::size_t v = 0; v < it->size(); ++v) {
      const std::string what = "buffer view " + std::to_string(v);
      if (!(*it)[v].is_object()) return what + " is not an object";
      if (std::string f = index_fault((*it)[v], "buffer", buffers, true, what); !f.empty())
        return f;
    }
  if (const auto it = doc.find("animations"); it != doc.end() && it->is_array())
    for (std::size_t a = 0; a < it->size(); ++a) {
      const nlohmann::json& anim = (*it)[a];
      const std::string what = "animation " + std::to_string(a);
      if (!anim.is_object()) return what + " is not an object";
      const auto samplers = anim.find("samplers"), channels = anim.find("channels");
      if (samplers == anim.end() || !samplers->is_array() || channels == anim.end() ||
          !channels->is_array())
        return what + " lacks its \"samplers\" or \"channels\" (glTF 2.0 requires both)";
      for (std::size_t k = 0; k < samplers->size(); ++k) {
        const std::string sw = what + "'s sampler " + std::to_string(k);
        if (!(*samplers)[k].is_object()) return sw + " is not an object";
        for (const char* key : {"input", "output"})
          if (std::string f = index_fault((*samplers)[k], key, accessors, true, sw); !f.empty())
            return f;
      }
      for (std::size_t k = 0; k < channels->size(); ++k) {
        const nlohmann::json& c = (*channels)[k];
        const std::string cw = what + "'s channel " + std::to_string(k);
        if (!c.is_object()) return cw + " is not an object";
        if (std::string f = index_fault(c, "sampler", samplers->size(), true, cw); !f.empty())
          return f;
        const auto target = c.find("target");
        if (target == c.end() || !target->is_object())
          return cw + " has no \"target\" (glTF 2.0 requires one)";
        if (!target->contains("path") || !(*target)["path"].is_string())
          return cw + "'s target has no \"path\" (glTF 2.0 requires one)";
        if (std::string f = index_fault(*target, "node", nodes, false, cw + "'s target");
            !f.empty())
          return f;
      }
    }
#else
  (void)text;  // built without nlohmann_json: the nesting check alone
#endif
  return {};
}

// A glTF's JSON: its nesting first (the parsers recurse), then what glTF
// requires.
std::string gltf_json_fault(std::string_view text, std::size_t offset) {
  if (std::string fault = json_nesting_fault(text, offset); !fault.empty()) return fault;
  return gltf_required_fault(text);
}

// A binary glTF's container (glTF 2.0 §4.4): a 12-byte header whose length
// is the file's, then chunks (length, type, data) that fit in it; the
// first, JSON, nests as glTF's JSON may.
std::string glb_fault(std::string_view bytes) {
  if (bytes.size() < 20) return "shorter than a glTF header and one chunk";
  const std::uint64_t stated = little_endian(bytes, 8, 4);
  if (stated != bytes.size())
    return "its header says " + std::to_string(stated) + " bytes but the file has " +
           std::to_string(bytes.size());
  for (std::size_t at = 12; at < bytes.size();) {
    if (bytes.size() - at < 8) return "a chunk header is cut short" + at_byte(at);
    const std::uint64_t length = little_endian(bytes, at, 4);
    if (length > bytes.size() - at - 8)
      return "a chunk" + at_byte(at) + " says " + std::to_string(length) +
             " bytes, more than the file holds after it";
    if (at == 12)
      if (std::string fault = gltf_json_fault(bytes.substr(20, length), 20); !fault.empty())
        return fault;
    at += 8 + static_cast<std::size_t>(length);
  }
  return {};
}

// deflate expands at most 1032 times (zlib's technical notes: "the maximum
// compression factor is 1032:1"); a compressed FBX array claiming more
// values than that is a lie Assimp would allocate.
constexpr std::uint64_t kDeflateMaxRatio = 1032;

// One FBX binary property (the FBX format as Blender's exporter documents
// it): a type code, then a scalar, a length-prefixed string or raw block,
// or an array (count, encoding, stored bytes). `p` moves past it.
std::string fbx_property_fault(std::string_view b, std::uint64_t& p, std::uint64_t end) {
  if (p >= end) return "a property list is cut short" + at_byte(p);
  const char type = b[static_cast<std::size_t>(p)];
  const std::uint64_t start = p++;
  auto need = [&](std::uint64_t n) { return end - p >= n; };
  switch (type) {
    case 'C':
    case 'Y':
    case 'I':
    case 'F':
    case 'D':
    case 'L': {
      const std::uint64_t size = type == 'C'                    ? 1
                                 : type == 'Y'                  ? 2
                                 : (type == 'I' || type == 'F') ? 4
                                                                : 8;
      if (!need(size)) return "a property is cut short" + at_byte(start);
      p += size;
      return {};
    }
    case 'S':
    case 'R': {
      if (!need(4)) return "a string property is cut short" + at_byte(start);
      const std::uint64_t length = little_endian(b, static_cast<std::size_t>(p), 4);
      p += 4;
      if (!need(length))
        return "a string property" + at_byte(start) + " says " + std::to_string(length) +
               " bytes, more than its record holds";
      p += length;
      return {};
    }
    case 'f':
    case 'i':
    case 'd':
    case 'l':
    case 'b': {
      const std::uint64_t stride = type == 'b' ? 1 : (type == 'f' || type == 'i') ? 4 : 8;
      if (!need(12)) return "an array property is cut short" + at_byte(start);
      const std::size_t q = static_cast<std::size_t>(p);
      const std::uint64_t count = little_endian(b, q, 4), encoding = little_endian(b, q + 4, 4),
                          stored = little_endian(b, q + 8, 4);
      p += 12;
      if (!need(stored))
        return "an array" + at_byte(start) + " says " + std::to_string(stored) +
               " stored bytes, more than its record holds";
      if (encoding == 0 && count * stride != stored)
        return "an array" + at_byte(start) + " of " + std::to_string(count) + " values stores " +
               std::to_string(stored) + " bytes, not " + std::to_string(count * stride);
      if (encoding == 1 && count * stride > kDeflateMaxRatio * stored + kDeflateMaxRatio)
        return "an array" + at_byte(start) + " says " + std::to_string(count) +
               " values, more than its " + std::to_string(stored) + " compressed bytes can hold";
      if (encoding > 1)
        return "an array" + at_byte(start) + " has encoding " + std::to_string(encoding) +
               " (0, raw, or 1, deflate, expected)";
      p += stored;
      return {};
    }
    default:
      return "a property" + at_byte(start) + " has the unknown type code " +
             std::to_string(static_cast<unsigned char>(type));
  }
}

// FBX binary: a 27-byte header with the version, then records (end offset,
// property count, property bytes, name length, name, properties, nested
// records, and a null record closing the nested ones), 32-bit fields before
// version 7500 and 64-bit from it; a null record ends the top level.
// Walked without recursion, as Assimp's tokenizer does with it.
std::string fbx_binary_fault(std::string_view b) {
  constexpr std::size_t kHeader = 27;
  if (b.size() < kHeader) return "shorter than an FBX binary header";
  const bool wide = little_endian(b, 23, 4) >= 7500;
  const int field = wide ? 8 : 4;
  const std::uint64_t record_head = 3 * static_cast<std::uint64_t>(field) + 1;
  const std::uint64_t size = b.size();
  std::vector<std::uint64_t> nested_end;  // per open record: where its nested records stop
  std::uint64_t at = kHeader;
  while (true) {
    if (!nested_end.empty() && at >= nested_end.back()) {
      // The open record's nested records are done: its null record follows.
      if (at != nested_end.back())
        return "a record" + at_byte(at) + " runs past the end of its parent";
      for (std::uint64_t k = 0; k < record_head; ++k)
        if (b[static_cast<std::size_t>(at + k)] != '\0')
          return "a nested list" + at_byte(at) + " does not end with a null record";
      at += record_head;
      nested_end.pop_back();
      continue;
    }
    const std::uint64_t limit = nested_end.empty() ? size : nested_end.back();
    if (limit - at < record_head) {
      if (nested_end.empty()) return "the file ends without the null record that closes it";
      return "a record" + at_byte(at) + " is cut short";
    }
    const std::size_t q = static_cast<std::size_t>(at);
    const std::uint64_t end = little_endian(b, q, field);
    const std::uint64_t properties = little_endian(b, q + static_cast<std::size_t>(field), field);
    const std::uint64_t property_bytes =
        little_endian(b, q + 2 * static_cast<std::size_t>(field), field);
    const std::uint64_t name_length =
        static_cast<unsigned char>(b[q + 3 * static_cast<std::size_t>(field)]);
    if (end == 0) {
      if (nested_end.empty()) return {};  // the top level's null record; the footer follows
      return "a null record" + at_byte(at) + " inside a nested list before its end";
    }
    if (end < at + record_head || end > limit)
      return "a record" + at_byte(at) + " says it ends at byte " + std::to_string(end) +
             ", outside " + (nested_end.empty() ? "the file" : "its parent");
    std::uint64_t p = at + record_head;
    if (end - p < name_length) return "a record's name" + at_byte(at) + " runs past its end";
    p += name_length;
    if (end - p < property_bytes)
      return "a record" + at_byte(at) + " says " + std::to_string(property_bytes) +
             " property bytes, more than it holds";
    if (properties > property_bytes)
      return "a record" + at_byte(at) + " says " + std::to_string(properties) + " properties in " +
             std::to_string(property_bytes) + " bytes";
    const std::uint64_t properties_end = p + property_bytes;
    for (std::uint64_t k = 0; k < properties; ++k)
      if (std::string fault = fbx_property_fault(b, p, properties_end); !fault.empty())
        return fault;
    at = properties_end;
    if (at < end) {
      if (end - at < record_head)
        return "a record" + at_byte(at) + " has no room for the null record its nested list needs";
      if (nested_end.size() >= kMaxSceneNesting)
        return "its records nest deeper than " + std::to_string(kMaxSceneNesting) + " levels" +
               at_byte(at);
      nested_end.push_back(end - record_head);
    }
  }
}

// FBX ASCII: braces nest, "*N" says an array of N values follows, and
// ';' starts a comment; strings are in double quotes.
std::string fbx_ascii_fault(std::string_view text) {
  std::size_t depth = 0;
  bool in_string = false, in_comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_comment) {
      in_comment = c != '\n';
    } else if (in_string) {
      in_string = c != '"';
    } else if (c == '"') {
      in_string = true;
    } else if (c == ';') {
      in_comment = true;
    } else if (c == '{') {
      if (++depth > kMaxSceneNesting)
        return "its braces nest deeper than " + std::to_string(kMaxSceneNesting) + " levels" +
               at_byte(i);
    } else if (c == '}' && depth > 0) {
      --depth;
    } else if (c == '*') {
      // Each of N values takes at least one character.
      std::uint64_t count = 0;
      std::size_t k = i + 1;
      for (; k < text.size() && text[k] >= '0' && text[k] <= '9' && count <= text.size(); ++k)
        count = count * 10 + static_cast<std::uint64_t>(text[k] - '0');
      if (k > i + 1 && count > text.size())
        return "an array" + at_byte(i) + " says more values than the file has bytes";
    }
  }
  return {};
}

}  // namespace

std::string scene_container_fault(const std::string& ext, std::string_view bytes) {
  if (ext == ".glb") return glb_fault(bytes);
  if (ext == ".gltf") return gltf_json_fault(bytes, 0);
  if (ext == ".fbx")
    return bytes.starts_with("Kaydara FBX Binary") ? fbx_binary_fault(bytes)
                                                   : fbx_ascii_fault(bytes);
  return {};
}

}  // namespace fg
