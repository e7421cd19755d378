// Errors from reading and validating input. Library code never throws or
// aborts on bad input: it returns an Error that says what kind of failure it
// is (a code), where it is (the file and the 1-based line; 0 when not tied
// to a line) and what was expected (the message). Messages speak of the
// model (a frame rate, a skeleton file), never of command-line flags: a tool
// that offers a flag for `field` can name it (apps/fatgraph does).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace fg {

// What kind of failure an Error is, for callers that react to the kind
// rather than print the message.
enum class ErrorCode : std::uint8_t {
  kInvalidInput,     // a file or value is malformed, inconsistent or out of bounds
  kIo,               // a file cannot be opened, read, written or renamed
  kNotFound,         // a named file, joint, clip or frame does not exist
  kUnsupported,      // well-formed but not handled (another skeleton topology, ...)
  kConflict,         // the file changed since it was read, or another program holds it
  kInvalidArgument,  // the caller's options or parameters break a documented bound
};

// The code's name in lower case with underscores ("invalid_input"), for
// JSON reports.
std::string_view error_code_name(ErrorCode code);

struct Error {
  Error() = default;
  // Error{file, line, message} is the common form; the code and the field
  // are for the errors a caller may react to or a tool may name a flag for.
  Error(std::string file_name, int line_number, std::string what,
        ErrorCode kind = ErrorCode::kInvalidInput, std::string parameter = {})
      : file(std::move(file_name)),
        line(line_number),
        message(std::move(what)),
        code(kind),
        field(std::move(parameter)) {}

  std::string file;
  int line = 0;
  std::string message;
  ErrorCode code = ErrorCode::kInvalidInput;
  // The option or parameter the error is about, in snake_case as the
  // library's option structs name it ("source_fps", "asf", "window"); empty
  // when the error is about the input itself.
  std::string field = {};

  // One line, "file:line: message" (or "file: message" without a line).
  std::string to_string() const;
};

// The same error with another code (and field): for the places where one
// Error{file, line, message} literal reads better than naming every member.
inline Error with_code(Error e, ErrorCode code, std::string field = {}) {
  e.code = code;
  e.field = std::move(field);
  return e;
}

// Either a value or an Error. Minimal stand-in for std::expected (C++23).
// [[nodiscard]]: a failure that nobody looks at is a bug.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  // Precondition: ok().
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Precondition: !ok().
  const Error& error() const { return std::get<Error>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Result for operations that produce nothing but may fail.
struct Ok {};
using Status = Result<Ok>;

}  // namespace fg
