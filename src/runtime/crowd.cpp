#include "fatgraph/runtime/crowd.h"

#include <algorithm>

#include "fatgraph/core/assert.h"

namespace fg::rt {

namespace {
// Characters claimed at a time: large enough that the shared counter is
// touched rarely, small enough to balance two to a few dozen threads.
constexpr std::size_t kChunk = 32;
}  // namespace

Crowd::Crowd(std::vector<Character> characters, int threads) : characters_(std::move(characters)) {
  int n =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  try {
    workers_.reserve(static_cast<std::size_t>(n > 1 ? n - 1 : 0));
    for (int t = 1; t < n; ++t) workers_.emplace_back([this] { work(); });
  } catch (...) {
    // A thread the system would not start (std::system_error), or no memory
    // for the list: the destructor does not run for a half-built object, and
    // unwinding would destroy the condition variables while started workers
    // wait on them (a hang in pthread_cond_destroy) and then joinable
    // threads (std::terminate). Stop and join them first.
    stop_workers();
    throw;
  }
}

Crowd::~Crowd() { stop_workers(); }

void Crowd::stop_workers() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void Crowd::run_chunks() {
  const std::size_t n = characters_.size();
  for (bool took_one = false;; took_one = true) {
    const std::size_t first = next_.fetch_add(kChunk, std::memory_order_relaxed);
    if (first >= n) return;
    if (!took_one) threads_used_.fetch_add(1, std::memory_order_relaxed);
    const std::size_t last = std::min(n, first + kChunk);
    for (std::size_t i = first; i < last; ++i) {
      characters_[i].update(dt_);
      if (fk_) characters_[i].forward_kinematics();
    }
  }
}

void Crowd::work() {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    run_chunks();
    {
      std::lock_guard lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }
}

void Crowd::update_range(std::size_t first, std::size_t count, float dt, bool world_transforms) {
  FG_ASSERT(first <= characters_.size() && count <= characters_.size() - first,
            "update_range: the range lies within characters()");
  for (std::size_t i = first; i < first + count; ++i) {
    characters_[i].update(dt);
    if (world_transforms) characters_[i].forward_kinematics();
  }
}

void Crowd::update(float dt, bool world_transforms) {
  if (workers_.empty()) {
    dt_ = dt;
    fk_ = world_transforms;
    next_.store(0, std::memory_order_relaxed);
    threads_used_.store(0, std::memory_order_relaxed);
    run_chunks();
    return;
  }
  {
    std::lock_guard lock(mutex_);
    dt_ = dt;
    fk_ = world_transforms;
    next_.store(0, std::memory_order_relaxed);
    threads_used_.store(0, std::memory_order_relaxed);
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  run_chunks();
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
}

}  // namespace fg::rt
