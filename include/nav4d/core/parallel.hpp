/// @file
/// @brief Splitting a range over a fixed number of threads, with no global state.
///
/// OpenCV's parallel_for_ runs on one process-wide pool whose size is a global setting; a library
/// that changed it per call would race with any other thread using OpenCV (nav4d's perception runs
/// optical flow beside the stereo matcher). parallel_chunks starts its own threads per call (tens
/// of microseconds, against milliseconds of work per call here) and rethrows the first exception
/// of any chunk after every thread has stopped.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace nav4d {

/// Calls fn(begin, end) on contiguous chunks covering [0, n), on `threads` threads (the caller is
/// one). The range is cut into up to 4 chunks per thread that the threads take in turn, so a
/// thread slowed by other work on its core takes fewer of them.
template <class F>
void parallel_chunks(int n, int threads, F&& fn) {
  if (n <= 0) return;
  const int k = std::clamp(threads, 1, n);
  if (k == 1) {
    fn(0, n);
    return;
  }
  const int chunks = std::min(n, 4 * k);
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(k));
  const auto run = [&](int worker) {
    try {
      for (int i = next++; i < chunks; i = next++) {
        fn(static_cast<int>(static_cast<long long>(n) * i / chunks),
           static_cast<int>(static_cast<long long>(n) * (i + 1) / chunks));
      }
    } catch (...) {
      errors[static_cast<std::size_t>(worker)] = std::current_exception();
      next = chunks;  // the others stop after their current chunk
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(k - 1));
  for (int i = 1; i < k; ++i) pool.emplace_back(run, i);
  run(0);
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace nav4d
