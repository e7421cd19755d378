#include "block_buffer.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace fg::detail {

BlockBuffer::BlockBuffer(std::size_t floats) : bytes_(floats * sizeof(float)) {
#if defined(__linux__)
  if (bytes_ >= (std::size_t{4} << 20)) {
    void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p != MAP_FAILED) {
      madvise(p, bytes_, MADV_HUGEPAGE);  // advice only; failure is harmless
      data_ = static_cast<float*>(p);
      mapped_ = true;
      return;
    }
  }
#endif
  owned_ = std::make_unique_for_overwrite<float[]>(floats);
  data_ = owned_.get();
}

BlockBuffer::~BlockBuffer() {
#if defined(__linux__)
  if (mapped_) munmap(data_, bytes_);
#endif
}

}  // namespace fg::detail
