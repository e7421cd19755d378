// The Khronos glTF validator (npm gltf-validator, which scripts/setup
// installs into tests/gltf/node_modules) run on a file from a test, through
// tests/gltf/validate.mjs.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"

namespace fg::test {

// Node's program (env FATGRAPH_NODE, else `node` on the PATH), or "".
inline std::string node_program() {
  if (const char* env = std::getenv("FATGRAPH_NODE"); env && *env)
    return ::access(env, X_OK) == 0 ? std::string(env) : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/node";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

inline std::filesystem::path gltf_test_dir() {
  return std::filesystem::path(FATGRAPH_SOURCE_DIR) / "tests" / "gltf";
}

// Why the validator cannot run on this machine, or "" when it can.
inline std::string gltf_validator_missing() {
  if (node_program().empty()) return "no node (Node.js) on this machine";
  if (!std::filesystem::exists(gltf_test_dir() / "node_modules" / "gltf-validator" /
                               "package.json"))
    return "the npm package gltf-validator is not installed in tests/gltf/node_modules "
           "(scripts/setup installs it with npm ci)";
  return {};
}

// The validator's report on `file` (validate.mjs's JSON: errors, warnings,
// infos, hints, messages), or a JSON object with "failed" holding its stderr.
inline nlohmann::json validate_gltf(const std::string& file) {
  const CliRun r = run_program(node_program(),
                               shq((gltf_test_dir() / "validate.mjs").string()) + " " + shq(file));
  if (r.status != 0 && r.status != 1) return {{"failed", r.err}};
  auto j = nlohmann::json::parse(r.out, nullptr, false);
  if (j.is_discarded()) return {{"failed", "not JSON: " + r.out + r.err}};
  return j;
}

// Whether a command failed only because this build writes no glTF (it was
// configured without tinygltf): the glTF tests then skip.
inline bool says_no_gltf_writer(const CliRun& r) {
  return r.status == 1 && r.err.find("configured without tinygltf") != std::string::npos;
}

}  // namespace fg::test

// Skips the current test when the validator cannot run, saying why.
#define FG_REQUIRE_GLTF_VALIDATOR()                                                     \
  do {                                                                                  \
    if (const std::string why = ::fg::test::gltf_validator_missing(); !why.empty())     \
      GTEST_SKIP() << "cannot run the Khronos glTF validator: " << why << ": skipping"; \
  } while (0)
