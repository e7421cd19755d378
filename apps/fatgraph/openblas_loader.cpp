#include "openblas_loader.h"

#include <dlfcn.h>

#include <string>

namespace fg::cli {

Result<OpenBlas> open_openblas() {
  static void* handle = [] {
    void* h = dlopen(FATGRAPH_OPENBLAS_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    return h ? h : dlopen("libopenblas.so.0", RTLD_NOW | RTLD_LOCAL);
  }();
  if (!handle)
    return Error{FATGRAPH_OPENBLAS_LIBRARY, 0,
                 "cannot open OpenBLAS (the SGEMM baseline); install libopenblas0-pthread"};
  OpenBlas blas;
  // POSIX guarantees a function pointer survives a trip through void*.
  blas.sgemm = reinterpret_cast<decltype(blas.sgemm)>(dlsym(handle, "cblas_sgemm"));
  blas.set_num_threads =
      reinterpret_cast<decltype(blas.set_num_threads)>(dlsym(handle, "openblas_set_num_threads"));
  if (!blas.sgemm || !blas.set_num_threads)
    return Error{FATGRAPH_OPENBLAS_LIBRARY, 0,
                 "OpenBLAS lacks cblas_sgemm or openblas_set_num_threads"};
  return blas;
}

}  // namespace fg::cli
