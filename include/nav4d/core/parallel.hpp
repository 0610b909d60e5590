/// @file
/// @brief Splitting a range over a fixed number of threads, with no global state.
///
/// OpenCV's parallel_for_ runs on one process-wide pool whose size is a global setting; a library
/// that changed it per call would race with any other thread using OpenCV (nav4d's perception runs
/// optical flow beside the stereo matcher). This splits [0, n) into `threads` contiguous chunks,
/// runs chunk 0 on the caller and the others on their own threads, and rethrows the first
/// exception of any chunk after all have finished.
#pragma once

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace nav4d {

/// Calls fn(begin, end) on contiguous chunks covering [0, n), at most `threads` at a time.
template <class F>
void parallel_chunks(int n, int threads, F&& fn) {
  if (n <= 0) return;
  const int k = std::clamp(threads, 1, n);
  if (k == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(k));
  const auto run = [&](int i) {
    const int b = static_cast<int>(static_cast<long long>(n) * i / k);
    const int e = static_cast<int>(static_cast<long long>(n) * (i + 1) / k);
    try {
      fn(b, e);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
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
