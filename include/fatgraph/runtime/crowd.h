// Many characters updated together on all cores. The worker threads are
// started once, by the constructor, and wait between frames; update() hands
// them contiguous runs of characters and returns when all are done, so a
// frame starts no thread and allocates nothing. Characters share the asset
// and nothing else, so there are no locks on the hot path.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "fatgraph/runtime/character.h"

namespace fg::rt {

class Crowd {
 public:
  // `threads` workers in all (the calling thread counts as one); 0 = every
  // hardware thread. The characters are the caller's (moved in). Throws
  // std::system_error when the system will not start that many threads,
  // having stopped and joined the ones it started.
  Crowd(std::vector<Character> characters, int threads);
  ~Crowd();
  Crowd(const Crowd&) = delete;
  Crowd& operator=(const Crowd&) = delete;

  // Every character's update(dt), then, when `world_transforms`, its forward
  // kinematics (Character::forward_kinematics()).
  void update(float dt, bool world_transforms = true);

  // The same for characters [first, first + count) only, on the calling
  // thread: for an engine's own job system, which may run disjoint ranges
  // on its threads at once (characters share nothing but the asset). Not
  // while update() runs. Precondition: the range lies within characters().
  void update_range(std::size_t first, std::size_t count, float dt, bool world_transforms = true);

  std::span<Character> characters() { return characters_; }
  std::span<const Character> characters() const { return characters_; }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // How many of those threads updated at least one character in the last
  // update() (1 to threads(); 0 before the first). A worker that wakes after
  // the others have claimed every chunk takes none, so a small crowd may use
  // fewer threads than it has.
  int threads_used() const { return threads_used_.load(std::memory_order_relaxed); }

 private:
  void work();
  void run_chunks();
  void stop_workers();

  std::vector<Character> characters_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  float dt_ = 0.0f;
  bool fk_ = true;
  std::atomic<std::size_t> next_{0};
  std::atomic<int> threads_used_{0};
};

}  // namespace fg::rt
