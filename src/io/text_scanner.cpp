#include "text_scanner.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "fatgraph/core/atomic_file.h"

namespace fg::detail {

namespace {
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }
bool is_line_end(char c) { return c == '\n' || c == '\r'; }
bool is_space(char c) { return is_blank(c) || is_line_end(c); }
}  // namespace

Result<std::string> read_text_file(const std::string& path, std::uint64_t max_bytes) {
  return read_regular_file(path, max_bytes);
}

bool parse_number(std::string_view token, double& out) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;  // from_chars refuses an explicit plus sign
  if (first == last) return false;
  // Only plain decimal numbers: from_chars would also take "nan" and "inf".
  const char c = (*first == '-' && first + 1 < last) ? first[1] : *first;
  if (!((c >= '0' && c <= '9') || c == '.')) return false;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (ec != std::errc() || ptr != last || !std::isfinite(value)) return false;
  out = value;
  return true;
}

bool parse_int(std::string_view token, long long& out) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last) return false;
  out = value;
  return true;
}

std::string quote_token(std::string_view token) {
  std::string s = "'";
  const std::size_t limit = 32;
  for (std::size_t i = 0; i < token.size() && i < limit; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      s += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      s += buf;
    }
  }
  if (token.size() > limit) s += "...";
  s += "'";
  return s;
}

void TextScanner::consume_line_end() {
  if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
  ++pos_;
  ++line_;
}

void TextScanner::skip_space() {
  while (pos_ < text_.size() && is_space(text_[pos_])) {
    if (is_line_end(text_[pos_]))
      consume_line_end();
    else
      ++pos_;
  }
}

bool TextScanner::skip_blanks_to_line_end() {
  while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
  return pos_ >= text_.size() || is_line_end(text_[pos_]);
}

std::string_view TextScanner::next_token() {
  skip_space();
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextScanner::next_token_on_line() {
  if (skip_blanks_to_line_end()) return {};
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextScanner::rest_of_line() {
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_line_end(text_[pos_])) ++pos_;
  std::string_view line = text_.substr(start, pos_ - start);
  if (pos_ < text_.size()) consume_line_end();
  return line;
}

std::string_view TextScanner::peek_token() {
  const std::size_t saved_pos = pos_;
  const int saved_line = line_;
  const std::string_view token = next_token();
  pos_ = saved_pos;
  line_ = saved_line;
  return token;
}

bool TextScanner::at_end() {
  skip_space();
  return pos_ >= text_.size();
}

}  // namespace fg::detail
