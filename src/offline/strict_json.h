// JSON text read under the limits a project file keeps. Private to
// src/offline (project_read.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "fatgraph/core/error.h"

namespace fg {

// Parses `text` as one JSON value with nothing after it, nested at most
// `max_depth` levels deep (deeper input would make every recursive step slow
// or overflow the stack) and with no key twice in one object (JSON readers
// differ on which one wins). The error names no file; its message starts
// "not valid JSON: " and its line is that of a syntax error (0 for the
// limits and for a number too large for a double). Never throws on bad text.
Result<nlohmann::json> parse_strict_json(const std::string& text, int max_depth);

}  // namespace fg
