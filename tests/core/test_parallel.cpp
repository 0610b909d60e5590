/// @file
/// @brief parallel_chunks: exact cover, thread counts, exceptions.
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
  EXPECT_EQ(running.load(), 0);   // nothing still running when the exception arrives
  EXPECT_LT(calls.load(), 8);     // and the remaining chunks were not started
}

}  // namespace
}  // namespace nav4d
