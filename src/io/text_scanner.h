// Internal: a whitespace tokenizer over a whole file held in memory, counting
// lines as it goes so that every parse error can name its line. CRLF, LF and
// lone CR all end a line. Shared by the BVH and ASF/AMC readers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "fatgraph/core/error.h"

namespace fg::detail {

// Reads a whole file. Refuses files over `max_bytes` without allocating them.
Result<std::string> read_text_file(const std::string& path, std::uint64_t max_bytes = 1ull << 31);

// Parses a decimal floating-point number: optional sign (+ or -), digits with
// an optional leading-dot fraction (".5"), optional exponent. Rejects NaN,
// infinities, overflow and trailing garbage.
bool parse_number(std::string_view token, double& out);
bool parse_int(std::string_view token, long long& out);

// Short printable rendering of a token for error messages (binary bytes
// escaped, long tokens cut).
std::string quote_token(std::string_view token);

class TextScanner {
 public:
  explicit TextScanner(std::string_view text) : text_(text) {}

  // Skips blanks and line ends.
  void skip_space();
  // Skips blanks but stops at a line end; returns true if one is next.
  bool skip_blanks_to_line_end();
  // Next whitespace-separated token after skipping space; empty at the end.
  std::string_view next_token();
  // Next token on the current line only; empty if the line has no more.
  std::string_view next_token_on_line();
  // The rest of the current line (without its line end) and moves past it.
  std::string_view rest_of_line();
  // Peeks the next token without consuming it.
  std::string_view peek_token();

  bool at_end();
  int line() const { return line_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  void consume_line_end();
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace fg::detail
