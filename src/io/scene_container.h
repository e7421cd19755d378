// What a scene file's container says about itself, checked before Assimp
// reads it. Assimp trusts the lengths and the nesting it finds: a glb
// chunk's length or an FBX array's count is allocated as read (gigabytes
// from a few bytes changed), and its glTF (rapidjson), FBX binary and FBX
// ASCII parsers recurse once per level of nesting, so a file of a few
// hundred thousand brackets overflows the stack. Real files nest a few
// levels deep and say true lengths; these checks refuse the others with a
// reason, and never read past `bytes`. A glTF's JSON must also hold the
// properties glTF 2.0 requires of accessors, buffer views and animations,
// with indices in range: Assimp dereferences them unchecked.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace fg {

// Deepest nesting accepted: of JSON objects and arrays in a glTF, of FBX
// records (binary) or braces (ASCII). Exporters write under ten.
inline constexpr std::size_t kMaxSceneNesting = 64;

// "" when the container of a file with extension `ext` (lower case, with
// the dot: ".fbx", ".glb", ".gltf", ".dae") holds together, else what is
// wrong, as a phrase for a message ("an array at byte 120 says ...").
// Collada is XML, which Assimp reads without recursion: always "".
std::string scene_container_fault(const std::string& ext, std::string_view bytes);

}  // namespace fg
