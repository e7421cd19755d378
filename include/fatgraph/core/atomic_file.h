// Safe file access for every reader and writer of the project. Writing: the
// bytes go to a temporary file in the same folder, which is flushed to disk
// and renamed over the target, so readers only ever see the old or the
// complete new version. Reading: regular files only, with a size limit, so
// that a FIFO, a device or a folder gives an error instead of a hang.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "fatgraph/core/error.h"

namespace fg {

// Identity and version of a file as seen by one read, to notice that another
// process replaced it before we write it back.
struct FileStamp {
  std::uint64_t device = 0;
  std::uint64_t inode = 0;
  std::int64_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};

// Reads a whole regular file (symlinks followed). Refuses an empty path, a
// NUL inside it, folders, FIFOs, devices and files over `max_bytes` before
// reading them. `stamp`, when given, receives the identity of what was read.
Result<std::string> read_regular_file(const std::string& path, std::uint64_t max_bytes,
                                      FileStamp* stamp = nullptr);

// Calls `write` with a stream to a temporary file beside `path`, flushes it
// to disk and renames it to `path`. A symlink is written through (its final
// target is replaced, the link stays); a special file (FIFO, device, folder)
// or a read-only file is refused; an existing file keeps its permissions.
// Temporary files left by killed earlier writers are removed. On any failure
// (a stream error, `write` returning an error or throwing) the temporary
// file is removed and the target left untouched; an error `write` returns
// comes back as it is (its file set to `path` when empty). Errors: kIo for
// the file system, kConflict when, with `unchanged_since`, the target is no
// longer the file that stamp describes (another process saved it meanwhile).
Status write_file_atomically(const std::string& path,
                             const std::function<Status(std::ostream&)>& write,
                             const FileStamp* unchanged_since = nullptr);

}  // namespace fg
