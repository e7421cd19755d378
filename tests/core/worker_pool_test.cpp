// The worker pool: every task once, the results of a serial loop, task 0 on
// the caller, threads started once and reused, nested and concurrent runs.
#include "fatgraph/core/worker_pool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <thread>
#include <vector>

namespace fg {
namespace {

// A task's result that depends on nothing but the task.
double work_of(int task) {
  double x = 0.0;
  for (int k = 1; k <= 200; ++k) x += std::sin(task * 0.001 * k) / k;
  return x;
}

// Threads of this process (Linux), or -1 where /proc cannot tell.
int process_threads() {
  std::error_code ec;
  int n = 0;
  for (std::filesystem::directory_iterator it("/proc/self/task", ec), end; !ec && it != end;
       it.increment(ec))
    ++n;
  return ec ? -1 : n;
}

TEST(WorkerPool, SizeIsFixedAtConstruction) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(WorkerPool(0).size(), cores);
  EXPECT_EQ(WorkerPool(1).size(), 1);
  EXPECT_EQ(WorkerPool(5).size(), 5);
  EXPECT_EQ(WorkerPool::shared().size(), cores);
  EXPECT_EQ(&WorkerPool::shared(), &WorkerPool::shared());
}

TEST(WorkerPool, RunsEveryTaskOnceWithTheSerialLoopsResults) {
  constexpr int kTasks = 5000;
  std::vector<double> serial(kTasks);
  for (int t = 0; t < kTasks; ++t) serial[static_cast<std::size_t>(t)] = work_of(t);
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    std::vector<double> out(kTasks, -1.0);
    std::vector<std::atomic<int>> calls(kTasks);
    std::atomic<int> bad_worker{0};
    pool.run(kTasks, [&](int task, int worker) {
      if (worker < 0 || worker >= pool.size()) bad_worker.fetch_add(1);
      calls[static_cast<std::size_t>(task)].fetch_add(1);
      out[static_cast<std::size_t>(task)] = work_of(task);
    });
    EXPECT_EQ(out, serial) << threads << " threads";
    EXPECT_EQ(bad_worker.load(), 0);
    for (int t = 0; t < kTasks; ++t)
      ASSERT_EQ(calls[static_cast<std::size_t>(t)].load(), 1) << "task " << t;
  }
}

TEST(WorkerPool, NoTasksCallsNothing) {
  WorkerPool pool(3);
  int calls = 0;
  pool.run(0, [&](int, int) { ++calls; });
  pool.run(-4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(WorkerPool, TaskZeroRunsOnTheCallingThread) {
  WorkerPool pool(4);
  const auto caller = std::this_thread::get_id();
  for (int repeat = 0; repeat < 20; ++repeat) {
    std::thread::id zero;
    int zero_worker = -1;
    pool.run(64, [&](int task, int worker) {
      if (task != 0) return;
      zero = std::this_thread::get_id();
      zero_worker = worker;
    });
    EXPECT_EQ(zero, caller);
    EXPECT_EQ(zero_worker, 0);
  }
}

// Tile tasks of the distance matrix wait for task 0 while it hands blocks
// out: the pool must let them, whichever thread takes them.
TEST(WorkerPool, TasksMayWaitForTaskZero) {
  WorkerPool pool(3);
  for (int repeat = 0; repeat < 50; ++repeat) {
    std::atomic<bool> zero_done{false};
    std::atomic<int> waited{0};
    pool.run(3, [&](int task, int) {
      if (task == 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        zero_done.store(true);
        zero_done.notify_all();
        return;
      }
      zero_done.wait(false);
      waited.fetch_add(1);
    });
    EXPECT_EQ(waited.load(), 2);
  }
}

// The threads are started once: the same thread serves a worker index in
// every run, and runs start no thread.
TEST(WorkerPool, ReusesItsThreadsAcrossRuns) {
  const int before = process_threads();
  WorkerPool pool(3);
  const int after = process_threads();
  if (before > 0) {
    EXPECT_EQ(after, before + 2);  // the caller is the third
  }
  auto run_once = [&](std::vector<std::thread::id>& ids, int& threads_seen) {
    ids.assign(3, std::thread::id{});
    std::atomic<int> most{0};
    pool.run(300, [&](int, int worker) {
      ids[static_cast<std::size_t>(worker)] = std::this_thread::get_id();  // one writer per slot
      const int now = process_threads();
      for (int m = most.load(); now > m && !most.compare_exchange_weak(m, now);) {
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    });
    threads_seen = most.load();
  };
  std::vector<std::thread::id> first, second;
  int seen_first = 0, seen_second = 0;
  run_once(first, seen_first);
  run_once(second, seen_second);
  if (after > 0) {
    EXPECT_EQ(seen_first, after);
    EXPECT_EQ(seen_second, after);
    EXPECT_EQ(process_threads(), after);
  }
  EXPECT_EQ(first[0], std::this_thread::get_id());
  std::set<std::thread::id> distinct;
  for (int w = 0; w < 3; ++w) {
    const auto a = first[static_cast<std::size_t>(w)], b = second[static_cast<std::size_t>(w)];
    if (a != std::thread::id{} && b != std::thread::id{}) {
      EXPECT_EQ(a, b) << "worker " << w;
    }
    if (a != std::thread::id{}) distinct.insert(a);
    if (b != std::thread::id{}) distinct.insert(b);
  }
  EXPECT_LE(distinct.size(), 3u);
  EXPECT_GE(distinct.size(), 2u);  // 300 tasks of 0.1 ms: the workers took some
}

TEST(WorkerPool, ARunInsideATaskRunsThereSerially) {
  WorkerPool pool(3);
  std::vector<std::atomic<int>> inner(8 * 16);
  pool.run(8, [&](int task, int worker) {
    const auto here = std::this_thread::get_id();
    pool.run(16, [&](int t, int w) {
      EXPECT_EQ(std::this_thread::get_id(), here);
      EXPECT_EQ(w, 0);
      inner[static_cast<std::size_t>(task * 16 + t)].fetch_add(1);
    });
    (void)worker;
  });
  for (const auto& c : inner) EXPECT_EQ(c.load(), 1);
}

TEST(WorkerPool, RunsFromSeveralThreadsTakeTurns) {
  WorkerPool pool(3);
  constexpr int kTasks = 2000;
  std::vector<double> a(kTasks), b(kTasks);
  auto fill = [&](std::vector<double>& out) {
    for (int repeat = 0; repeat < 5; ++repeat)
      pool.run(kTasks, [&](int task, int) { out[static_cast<std::size_t>(task)] = work_of(task); });
  };
  std::thread other([&] { fill(b); });
  fill(a);
  other.join();
  for (int t = 0; t < kTasks; ++t) {
    ASSERT_EQ(a[static_cast<std::size_t>(t)], work_of(t));
    ASSERT_EQ(b[static_cast<std::size_t>(t)], work_of(t));
  }
}

// Last in this file: it may size the shared pool. ctest runs every test in
// a process of its own, so the pool is not started yet and both halves
// run; run together, earlier tests started it, and only the refusal is
// checked.
TEST(WorkerPool, TheSharedPoolIsSizedOnlyBeforeItsFirstUse) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool before_first_use = WorkerPool::set_shared_size(1);
  EXPECT_EQ(WorkerPool::shared().size(), before_first_use ? 1 : cores);
  EXPECT_FALSE(WorkerPool::set_shared_size(2));  // started: no change
  EXPECT_EQ(WorkerPool::shared().size(), before_first_use ? 1 : cores);
}

}  // namespace
}  // namespace fg
