// OpenBLAS, opened at run time by the one command that uses it (`bench
// distance`, for its same-run SGEMM baseline). Linking it would start its
// thread pool in every command at load time, although no other command
// makes a BLAS call.
#pragma once

#include <cblas.h>

#include "fatgraph/core/error.h"

namespace fg::cli {

struct OpenBlas {
  decltype(&cblas_sgemm) sgemm = nullptr;
  decltype(&openblas_set_num_threads) set_num_threads = nullptr;
};

// dlopen()s the library found at configure time (else libopenblas.so.0 on
// the loader's path) once, and looks up the two functions. Errors: the
// library or a function is missing.
Result<OpenBlas> open_openblas();

}  // namespace fg::cli
