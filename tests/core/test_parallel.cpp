/// @file
/// @brief parallel_chunks and WorkerPool: exact cover, thread counts, exceptions, reuse.
#include "nav4d/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace nav4d {
namespace {

TEST(ParallelChunks, CoversTheRangeExactlyOnceForAnyThreadCount) {
  for (int n : {1, 2, 7, 480}) {
    for (int threads : {1, 2, 3, 64}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      std::atomic<int> calls{0};
      parallel_chunks(n, threads, [&](int b, int e) {
        ++calls;
        for (int i = b; i < e; ++i) ++hits[static_cast<std::size_t>(i)];
      });
      for (const auto& h : hits) EXPECT_EQ(h.load(), 1) << "n " << n << " threads " << threads;
      EXPECT_EQ(calls.load(), threads == 1 ? 1 : std::min(n, 4 * std::min(n, threads)));
    }
  }
  int calls = 0;
  parallel_chunks(0, 4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelChunks, RunsChunksOnSeparateThreads) {
  // Each chunk waits until all four threads have started one, so no thread can take them all.
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> started{0};
  parallel_chunks(4, 4, [&](int, int) {
    {
      const std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    }
    ++started;
    while (started.load() < 4) std::this_thread::yield();
  });
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids.count(std::this_thread::get_id()), 1u);  // the caller is one of them
}

TEST(ParallelChunks, RethrowsAfterEveryThreadStopped) {
  std::atomic<int> running{0};
  std::atomic<int> calls{0};
  EXPECT_THROW(parallel_chunks(64, 2,
                               [&](int b, int) {
                                 ++running;
                                 ++calls;
                                 std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                 --running;
                                 if (b == 0) throw std::runtime_error("chunk failed");
                               }),
               std::runtime_error);
  EXPECT_EQ(running.load(), 0);  // nothing still running when the exception arrives
  EXPECT_LT(calls.load(), 8);    // and the remaining chunks were not started
}

TEST(WorkerPool, ReusedAcrossManyCallsCoversEachRangeOnceAndKeepsItsThreads) {
  WorkerPool pool(2);
  EXPECT_EQ(pool.threads(), 2);
  std::mutex m;
  std::set<std::thread::id> ids;
  for (int call = 0; call < 500; ++call) {
    const int n = 1 + call % 37;
    std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
    pool.chunks(n, [&](int b, int e) {
      {
        const std::lock_guard<std::mutex> lock(m);
        ids.insert(std::this_thread::get_id());
      }
      for (int i = b; i < e; ++i) ++hits[static_cast<std::size_t>(i)];
    });
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1) << "call " << call;
  }
  EXPECT_LE(ids.size(), 2u);  // the caller and the one worker, never a new thread per call
}

TEST(WorkerPool, CallsAfterTheWorkersFellAsleepAndPoolsLargerThanTheMachineComplete) {
  // Calls spaced wider than the spin (the workers then sleep and must be woken), calls in a
  // burst (they find the workers spinning), and a pool of more threads than cores, whose idle
  // spinners must leave the cores to the ones with work: every range covered exactly once.
  for (const int threads : {2, 9}) {
    WorkerPool pool(threads);
    for (int call = 0; call < 40; ++call) {
      if (call % 4 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const int n = 3 + call % 29;
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      pool.chunks(n, [&](int b, int e) {
        for (int i = b; i < e; ++i) ++hits[static_cast<std::size_t>(i)];
      });
      for (const auto& h : hits) ASSERT_EQ(h.load(), 1) << threads << " threads, call " << call;
    }
  }
}

TEST(WorkerPool, RethrowsAndStaysUsable) {
  WorkerPool pool(3);
  EXPECT_THROW(pool.chunks(30,
                           [&](int b, int) {
                             if (b == 0) throw std::runtime_error("chunk failed");
                           }),
               std::runtime_error);
  std::atomic<int> sum{0};
  pool.chunks(100, [&](int b, int e) { sum += e - b; });
  EXPECT_EQ(sum.load(), 100);
  WorkerPool single(1);  // the caller alone: one call over the whole range
  int calls = 0;
  single.chunks(10, [&](int b, int e) {
    ++calls;
    EXPECT_EQ(b, 0);
    EXPECT_EQ(e, 10);
  });
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace nav4d
