// Running the `fatgraph` command from a test as a user would: through the
// shell, with both streams captured and the exit status decoded.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fg::test {

struct CliRun {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs `program` with `args` (already shell-quoted), capturing both streams.
// `shell_before` runs first in the same shell (e.g. "ulimit -v N; ").
inline CliRun run_program(const std::string& program, const std::string& args,
                          const std::string& shell_before = {}) {
  namespace fs = std::filesystem;
  const fs::path err_file =
      fs::temp_directory_path() / ("fatgraph_cli_err_" + std::to_string(::getpid()));
  const std::string cmd =
      shell_before + "'" + program + "' " + args + " 2>'" + err_file.string() + "' </dev/null";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int raw = ::pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  fs::remove(err_file);
  return r;
}

// Runs the CLI with `args`, as run_program().
inline CliRun run_cli(const std::string& args, const std::string& shell_before = {}) {
  return run_program(FATGRAPH_CLI, args, shell_before);
}

// Single-quoted for the shell (paths in tests hold no quote).
inline std::string shq(const std::string& s) { return "'" + s + "'"; }

}  // namespace fg::test
