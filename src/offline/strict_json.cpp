#include "strict_json.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "utf8_text.h"

namespace fg {

namespace {

using json = nlohmann::json;

// Line (1-based) of byte `byte` (1-based, as nlohmann counts) in `text`.
int line_of_byte(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(text.size(), byte > 0 ? byte - 1 : 0);
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

// nlohmann's message without its "[json.exception...] parse error at line
// L, column C: " prefix (we give the line ourselves).
std::string parse_message(const std::string& what) {
  std::string m = what;
  if (const auto b = m.find("] "); b != std::string::npos && m.rfind("[json.exception", 0) == 0)
    m = m.substr(b + 2);
  if (m.rfind("parse error", 0) == 0) {
    if (const auto c = m.find(": "); c != std::string::npos) m = m.substr(c + 2);
  }
  return m;
}

// Builds the value from nlohmann's SAX events and stops the parse (returns
// false) at the first event past a limit or at a syntax error, keeping the
// error instead of throwing it.
class StrictBuilder final : public json::json_sax_t {
 public:
  StrictBuilder(json& root, const std::string& text, int max_depth)
      : root_(root), text_(text), max_depth_(static_cast<std::size_t>(max_depth)) {}

  const std::optional<Error>& error() const { return error_; }

  bool null() override { return value(nullptr); }
  bool boolean(bool v) override { return value(v); }
  bool number_integer(number_integer_t v) override { return value(v); }
  bool number_unsigned(number_unsigned_t v) override { return value(v); }
  bool number_float(number_float_t v, const string_t&) override { return value(v); }
  bool string(string_t& v) override { return value(std::move(v)); }
  bool binary(binary_t& v) override { return value(std::move(v)); }

  bool start_object(std::size_t) override {
    if (!within_depth()) return false;
    open_.push_back(add(json::object()));
    keys_.emplace_back();
    return true;
  }
  bool key(string_t& k) override {
    if (!within_depth()) return false;
    if (!keys_.back().insert(k).second)
      return fail(0, "the key " + printable(k) + " appears twice in one object");
    slot_ = &(*open_.back())[k];
    return true;
  }
  bool end_object() override {
    open_.pop_back();
    keys_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    if (!within_depth()) return false;
    open_.push_back(add(json::array()));
    return true;
  }
  bool end_array() override {
    open_.pop_back();
    return true;
  }

  // A syntax error has a byte position; a number too large for a double
  // (out_of_range.406) has none.
  bool parse_error(std::size_t, const std::string&, const json::exception& ex) override {
    const auto* syntax = dynamic_cast<const json::parse_error*>(&ex);
    return fail(syntax ? line_of_byte(text_, syntax->byte) : 0, parse_message(ex.what()));
  }

 private:
  bool value(json v) {
    if (!within_depth()) return false;
    add(std::move(v));
    return true;
  }

  // Where `v` goes: the root, the end of the innermost array, or the member
  // of the innermost object whose key came last.
  json* add(json v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& parent = *open_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(v));
      return &parent.back();
    }
    *slot_ = std::move(v);
    return slot_;
  }

  // Every value, key or container starts inside at most max_depth open ones.
  bool within_depth() {
    if (open_.size() <= max_depth_) return true;
    return fail(0, "nested more than " + std::to_string(max_depth_) + " levels deep");
  }

  bool fail(int line, std::string message) {
    error_ = Error{"", line, "not valid JSON: " + std::move(message)};
    return false;
  }

  json& root_;
  const std::string& text_;
  std::size_t max_depth_;
  std::vector<json*> open_;                  // containers being filled, innermost last
  std::vector<std::set<std::string>> keys_;  // keys seen in each open object
  json* slot_ = nullptr;                     // the member the next value of an object fills
  std::optional<Error> error_;
};

}  // namespace

Result<json> parse_strict_json(const std::string& text, int max_depth) {
  json root;
  StrictBuilder builder(root, text, max_depth);
  if (!json::sax_parse(text, &builder)) {
    if (builder.error()) return *builder.error();
    return Error{"", 0, "not valid JSON"};  // a parse stopped without saying why: not expected
  }
  return root;
}

}  // namespace fg
