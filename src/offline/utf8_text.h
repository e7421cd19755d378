// UTF-8 checks for the text a project file holds, and the quoting of a
// user's string in a one-line error message. Private to src/offline.
#pragma once

#include <string>
#include <string_view>

namespace fg {

// Whether `s` is well-formed UTF-8 (no overlong forms, no UTF-16
// surrogates, nothing above U+10FFFF).
bool valid_utf8(std::string_view s);

// `s` in single quotes for a one-line message: bytes that are not UTF-8
// text, and control characters, written as \xNN; long strings cut (the
// message then gives the full length).
std::string printable(std::string_view s);

}  // namespace fg
