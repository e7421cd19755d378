// Uninitialised float storage for the distance engine's two block buffers.
#pragma once

#include <cstddef>
#include <memory>

namespace fg::detail {

// The two block buffers (tens of MB for long corpora). Fresh anonymous
// pages, not a zero-filled vector: nothing reads them before the tiles
// write them, and on Linux transparent huge pages (where enabled) make one
// page fault per 2 MB instead of per 4 KB; repeated region calls (DTW, the
// benchmark's slabs) were spending half their time in faults and memset.
class BlockBuffer {
 public:
  explicit BlockBuffer(std::size_t floats);
  ~BlockBuffer();
  BlockBuffer(const BlockBuffer&) = delete;
  BlockBuffer& operator=(const BlockBuffer&) = delete;
  float* data() { return data_; }

 private:
  std::size_t bytes_;
  float* data_ = nullptr;
  bool mapped_ = false;
  std::unique_ptr<float[]> owned_;
};

}  // namespace fg::detail
