// A fixed set of worker threads, started once and reused by every parallel
// loop of the process (the distance matrix, the graph build), so that a
// loop costs a wake-up rather than thread starts.
#pragma once

#include <memory>
#include <type_traits>

namespace fg {

class WorkerPool {
 public:
  // `threads` threads take part in each run, the calling thread included
  // (threads − 1 are started here and live until the pool is destroyed);
  // 0 or less = std::thread::hardware_concurrency(), and at least 1.
  explicit WorkerPool(int threads = 0);
  ~WorkerPool();  // waits for the threads to end; no run may be in progress
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // The threads that take part in a run, the caller's included.
  int size() const noexcept;

  // Calls fn(task, worker) once for every task in [0, task_count) and
  // returns when all of those calls have returned. The calling thread runs
  // task 0 before any other, then takes further tasks like the pool's
  // threads; tasks are handed out in increasing order to whichever is free.
  // `worker` in [0, size()) names the thread (0 = the caller), e.g. to
  // index per-thread scratch. Every task may run concurrently with task 0,
  // but only tasks already taken are guaranteed to be running, so a task
  // may wait for task 0 and never for a later one.
  // Runs from several threads at once take turns; a run from inside one of
  // this pool's own tasks runs its tasks one after another on that thread.
  // Precondition: fn does not throw (fatgraph's loops report errors through
  // their results); an exception that escapes fn calls std::terminate.
  // Allocates nothing.
  template <typename Fn>
  void run(int task_count, Fn&& fn) {
    using F = std::remove_reference_t<Fn>;
    run_tasks(
        task_count,
        [](void* context, int task, int worker) { (*static_cast<F*>(context))(task, worker); },
        const_cast<void*>(static_cast<const void*>(std::addressof(fn))));
  }

  // One pool for the whole process, of hardware_concurrency() threads,
  // created on first use: what library calls use unless given their own.
  static WorkerPool& shared();

  // How many threads shared() will have (0 = hardware_concurrency()), for a
  // program that takes a thread count once (fatgraph's --threads) and then
  // calls library functions that use the shared pool. Only before the
  // shared pool's first use, and before any other thread may use it:
  // returns false, changing nothing, once it exists.
  static bool set_shared_size(int threads);

 private:
  using Task = void (*)(void* context, int task, int worker);
  void run_tasks(int task_count, Task task, void* context) noexcept;

  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace fg
