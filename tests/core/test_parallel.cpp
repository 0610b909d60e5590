/// @file
/// @brief parallel_chunks: exact cover, thread counts, exceptions.
#include "nav4d/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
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
      EXPECT_EQ(calls.load(), std::min(n, threads));
    }
  }
  int calls = 0;
  parallel_chunks(0, 4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelChunks, RunsChunksOnSeparateThreads) {
  std::mutex m;
  std::set<std::thread::id> ids;
  parallel_chunks(4, 4, [&](int, int) {
    const std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids.count(std::this_thread::get_id()), 1u);  // chunk 0 on the caller
}

TEST(ParallelChunks, RethrowsAfterEveryChunkFinished) {
  std::atomic<int> finished{0};
  EXPECT_THROW(parallel_chunks(8, 4,
                               [&](int b, int) {
                                 if (b >= 4) throw std::runtime_error("chunk failed");
                                 ++finished;
                               }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 2);
}

}  // namespace
}  // namespace nav4d
