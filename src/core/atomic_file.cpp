#include "fatgraph/core/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>

namespace fg {

namespace {

namespace fs = std::filesystem;

FileStamp stamp_of(const struct stat& st) {
  FileStamp s;
  s.device = static_cast<std::uint64_t>(st.st_dev);
  s.inode = static_cast<std::uint64_t>(st.st_ino);
  s.size = static_cast<std::int64_t>(st.st_size);
  s.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  return s;
}

// Closes a file descriptor on every path out of a scope.
struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string path_problem(const std::string& path) {
  if (path.empty()) return "no file name given";
  if (path.find('\0') != std::string::npos) return "the file name contains a NUL byte";
  return {};
}

// What a write should replace: the final target of a symlink chain, so that
// the link stays a link and the file it points to changes.
Result<std::string> write_target(const std::string& path) {
  std::string target = path;
  for (int hops = 0;; ++hops) {
    struct stat st;
    if (::lstat(target.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return target;
    if (hops == 40) return Error{path, 0, "too many levels of symbolic links"};
    std::error_code ec;
    const fs::path link = fs::read_symlink(target, ec);
    if (ec) return Error{path, 0, "cannot read the symbolic link: " + ec.message()};
    target = (link.is_absolute() ? link : fs::path(target).parent_path() / link).string();
  }
}

// "<name>.tmp<pid>" files of writers that no longer run (killed mid-write).
void remove_stale_temporaries(const fs::path& target) {
  const std::string prefix = target.filename().string() + ".tmp";
  fs::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  DIR* dir = ::opendir(folder.c_str());
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    ::unlink((folder / name).c_str());
  }
  ::closedir(dir);
}

bool sync_path(const std::string& path, int flags) {
  Fd fd(::open(path.c_str(), flags | O_CLOEXEC));
  return fd.fd >= 0 && ::fsync(fd.fd) == 0;
}

}  // namespace

Result<std::string> read_regular_file(const std::string& path, std::uint64_t max_bytes,
                                      FileStamp* stamp) {
  if (const std::string p = path_problem(path); !p.empty()) return Error{path, 0, p};
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    return errno == ENOENT
               ? Error{path, 0, "does not exist", ErrorCode::kNotFound}
               : Error{path, 0,
                       std::string("cannot open file for reading: ") + std::strerror(errno),
                       ErrorCode::kIo};
  if (S_ISDIR(st.st_mode)) return Error{path, 0, "is a folder, not a file"};
  if (!S_ISREG(st.st_mode))
    return Error{path, 0, "is not a regular file (a FIFO, socket or device?)"};
  // O_NONBLOCK: should the path have become a FIFO since, open must not wait.
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.fd < 0)
    return Error{path, 0, std::string("cannot open file for reading: ") + std::strerror(errno),
                 ErrorCode::kIo};
  if (::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode))
    return Error{path, 0, "is not a regular file (a FIFO, socket or device?)"};
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    return Error{path, 0,
                 "file is too large (" + std::to_string(st.st_size) + " bytes; limit " +
                     std::to_string(max_bytes) + ")"};
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::read(fd.fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      return Error{path, 0, std::string("read error: ") + std::strerror(errno), ErrorCode::kIo};
    if (n == 0) break;  // shrank while we read: take what is there
    done += static_cast<std::size_t>(n);
  }
  text.resize(done);
  if (stamp) *stamp = stamp_of(st);
  return text;
}

Status write_file_atomically(const std::string& path,
                             const std::function<Status(std::ostream&)>& write,
                             const FileStamp* unchanged_since) {
  if (const std::string p = path_problem(path); !p.empty()) return Error{path, 0, p};
  auto resolved = write_target(path);
  if (!resolved) return resolved.error();
  const std::string target = *resolved;
  struct stat st;
  const bool exists = ::stat(target.c_str(), &st) == 0;
  if (exists) {
    if (S_ISDIR(st.st_mode)) return Error{path, 0, "is a folder; give a file name"};
    if (!S_ISREG(st.st_mode))
      return Error{path, 0, "is not a regular file (a FIFO or device); refusing to write to it"};
    // The mode bits too: root may write a 0444 file, but its owner said no.
    if ((st.st_mode & 0222) == 0 || ::access(target.c_str(), W_OK) != 0)
      return Error{path, 0, "the file is read-only; not replacing it", ErrorCode::kIo};
  }
  // Held from the check below until the rename, so that two writers that
  // both read this version cannot both replace it.
  Fd lock(-1);
  if (unchanged_since) {
    const char* changed =
        "changed since it was read (another fatgraph command saved it meanwhile?); nothing "
        "was saved: run the command again";
    if (!exists) return Error{path, 0, changed, ErrorCode::kConflict};
    lock.fd = ::open(target.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (lock.fd < 0 || ::flock(lock.fd, LOCK_EX) != 0)
      return Error{path, 0, std::string("cannot lock the file: ") + std::strerror(errno),
                   ErrorCode::kIo};
    struct stat now;
    if (::stat(target.c_str(), &now) != 0 || !(stamp_of(now) == *unchanged_since))
      return Error{path, 0, changed, ErrorCode::kConflict};
  }
  remove_stale_temporaries(target);
  // Same folder as the target so that the rename never crosses a filesystem.
  const std::string tmp = target + ".tmp" + std::to_string(::getpid());
  std::string failure;
  Status written = Ok{};  // the writer's own error, returned as it is
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      return Error{path, 0, std::string("cannot create file: ") + std::strerror(errno),
                   ErrorCode::kIo};
    try {
      written = write(out);
    } catch (const std::exception& e) {  // e.g. a JSON dump refusing its text
      failure = std::string("cannot write: ") + e.what();
    }
    out.flush();
    if (written && failure.empty() && !out) failure = "write failed (disk full?)";
  }
  if (!written) {
    std::error_code ec;
    fs::remove(tmp, ec);
    Error e = written.error();
    if (e.file.empty()) e.file = path;
    return e;
  }
  std::error_code ec;
  if (failure.empty() && exists && ::chmod(tmp.c_str(), st.st_mode & 07777) != 0)
    failure = std::string("cannot keep the file's permissions: ") + std::strerror(errno);
  // On disk before the rename: a crash must not leave an empty file in place.
  if (failure.empty() && !sync_path(tmp, O_RDONLY))
    failure = std::string("cannot flush the file to disk: ") + std::strerror(errno);
  if (failure.empty()) {
    fs::rename(tmp, target, ec);
    if (ec) failure = "cannot rename temporary file into place: " + ec.message();
  }
  if (!failure.empty()) {
    fs::remove(tmp, ec);
    return Error{path, 0, failure, ErrorCode::kIo};
  }
  // The rename itself lives in the folder; some filesystems cannot sync one.
  fs::path folder = fs::path(target).parent_path();
  sync_path(folder.empty() ? "." : folder.string(), O_RDONLY | O_DIRECTORY);
  return Ok{};
}

}  // namespace fg
