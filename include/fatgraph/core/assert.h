// FG_ASSERT(condition, what): checks a precondition that a declaration's
// comment states ("Precondition: ..."). Bad input from files and users gets
// an Error; a broken precondition is a bug in the caller, so it stops the
// program with the place and the condition. Checked in Debug, sanitized and
// fuzzing builds (FATGRAPH_ASSERTS); compiled out elsewhere, where the
// conditions cost time on hot paths.
#pragma once

#if defined(FATGRAPH_ASSERTS)
#define FG_ASSERT(condition, what)    \
  ((condition) ? static_cast<void>(0) \
               : ::fg::detail::assertion_failed(#condition, what, __FILE__, __LINE__))
#else
#define FG_ASSERT(condition, what) static_cast<void>(0)
#endif

namespace fg::detail {

// Prints "file:line: precondition failed: what (condition)" and aborts.
[[noreturn]] void assertion_failed(const char* condition, const char* what, const char* file,
                                   int line);

}  // namespace fg::detail
