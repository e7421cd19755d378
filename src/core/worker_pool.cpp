#include "fatgraph/core/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace fg {

namespace {

// The pool whose task the current thread is running, if any: a run from
// inside a task would otherwise wait for itself.
thread_local const WorkerPool* current_pool = nullptr;

}  // namespace

struct WorkerPool::State {
  int size = 1;
  std::mutex turn;  // one run at a time

  // The current run, published under `mutex` by bumping `generation`.
  std::mutex mutex;
  std::condition_variable wake;  // a new run, or the end
  std::condition_variable idle;  // the last worker left the run
  std::uint64_t generation = 0;
  bool stopping = false;
  int busy = 0;  // pool threads not yet done with the current run
  Task task = nullptr;
  void* context = nullptr;
  int task_count = 0;
  std::atomic<int> next_task{0};

  std::vector<std::jthread> threads;

  void take_tasks(int worker) {
    for (int t = next_task.fetch_add(1, std::memory_order_relaxed); t < task_count;
         t = next_task.fetch_add(1, std::memory_order_relaxed))
      task(context, t, worker);
  }

  void work(const WorkerPool* pool, int worker) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(mutex);
        wake.wait(lock, [&] { return stopping || generation != seen; });
        if (stopping) return;
        seen = generation;
      }
      current_pool = pool;
      take_tasks(worker);
      std::lock_guard lock(mutex);
      if (--busy == 0) idle.notify_one();
    }
  }
};

WorkerPool::WorkerPool(int threads) : state_(std::make_unique<State>()) {
  const int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  state_->size = std::max(1, n);
  state_->threads.reserve(static_cast<std::size_t>(state_->size - 1));
  for (int w = 1; w < state_->size; ++w)
    state_->threads.emplace_back([this, w] { state_->work(this, w); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(state_->mutex);
    state_->stopping = true;
  }
  state_->wake.notify_all();
  state_->threads.clear();  // joins
}

int WorkerPool::size() const noexcept { return state_->size; }

void WorkerPool::run_tasks(int task_count, Task task, void* context) noexcept {
  if (task_count <= 0) return;
  State& s = *state_;
  if (s.size == 1 || task_count == 1 || current_pool == this) {
    for (int t = 0; t < task_count; ++t) task(context, t, 0);
    return;
  }
  std::lock_guard turn(s.turn);
  {
    std::lock_guard lock(s.mutex);
    s.task = task;
    s.context = context;
    s.task_count = task_count;
    s.next_task.store(1, std::memory_order_relaxed);  // task 0 is the caller's
    s.busy = s.size - 1;
    ++s.generation;
  }
  s.wake.notify_all();
  const WorkerPool* outer = std::exchange(current_pool, this);  // another pool's task, or none
  task(context, 0, 0);
  s.take_tasks(0);
  current_pool = outer;
  // The workers' last writes happen before their `busy` decrement, which
  // this wait reads under the same mutex.
  std::unique_lock lock(s.mutex);
  s.idle.wait(lock, [&] { return s.busy == 0; });
}

namespace {
std::atomic<int> shared_size{0};
std::atomic<bool> shared_created{false};
}  // namespace

WorkerPool& WorkerPool::shared() {
  static WorkerPool pool([] {
    shared_created.store(true);
    return shared_size.load();
  }());
  return pool;
}

bool WorkerPool::set_shared_size(int threads) {
  if (shared_created.load()) return false;
  shared_size.store(threads);
  return true;
}

}  // namespace fg
