#include "fatgraph/core/assert.h"

#include <cstdio>
#include <cstdlib>

namespace fg::detail {

void assertion_failed(const char* condition, const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: precondition failed: %s (%s)\n", file, line, what, condition);
  std::abort();
}

}  // namespace fg::detail
