// The compiled asset on disk (`*.fg`): one little-endian binary file.
//
// Layout: a 32-byte header, then the payload.
//   bytes 0-7    magic "FATGRAPH"
//   bytes 8-11   format version (kAssetVersion)
//   bytes 12-15  0 (reserved)
//   bytes 16-23  payload length in bytes
//   bytes 24-31  FNV-1a 64-bit hash of the payload
// The payload is a sequence of counted arrays (docs/runtime.md lists them).
// Loading checks the magic, the version, the length against the file size
// and the hash before reading anything, then every count against the bytes
// left and every index with validate_asset(), so a truncated, corrupt or
// hostile file is refused with one line and never read out of bounds.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/runtime/asset.h"

namespace fg::rt {

// Version 2 added the height and the parameter spaces, version 3 the legs
// and their foot contacts.
inline constexpr std::uint32_t kAssetVersion = 3;
// Larger files are refused before reading (a corrupt length, /dev/zero).
inline constexpr std::uint64_t kMaxAssetBytes = std::uint64_t{4} << 30;

// The file's bytes, for any asset data whose counts fit its vectors: invalid
// data serialize too (the corruption tests craft hostile files this way);
// save_asset() writes only a checked Asset, and deserialize_asset() refuses
// what validate_asset() refuses. Pass `asset.data()` for an Asset.
std::vector<std::uint8_t> serialize_asset(const AssetData& asset);

// Parses bytes made by serialize_asset(); `file` names the errors.
[[nodiscard]] Result<Asset> deserialize_asset(std::span<const std::uint8_t> bytes,
                                              const std::string& file);

// Writes atomically (temporary file, then rename). Refuses an unchecked
// (default-constructed) asset.
[[nodiscard]] Status save_asset(const std::string& path, const Asset& asset);

// Reads a regular file of at most kMaxAssetBytes in one read, then parses it.
[[nodiscard]] Result<Asset> load_asset(const std::string& path);

}  // namespace fg::rt
