/// @file
/// @brief Splitting a range over a fixed number of threads, with no global state.
///
/// OpenCV's parallel_for_ runs on one process-wide pool whose size is a global setting; a library
/// that changed it per call would race with any other thread using OpenCV (nav4d's perception runs
/// optical flow beside the stereo matcher). A WorkerPool is owned by its user (the stereo matcher
/// keeps one): its threads start once and wait between calls, so a call costs a wake-up instead of
/// a thread start. A sleeping thread's wake-up costs about 60 µs on this machine (a millisecond
/// and more per stereo match of some 25 calls), so the waits spin first (kSpin, with a pause
/// instruction between looks and a yield of the core every 64, for threads that have work) and
/// sleep only when no call or completion comes within it.
/// parallel_chunks is the same on a pool made for one call.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace nav4d {

/// One look of a busy wait (`look` counts them from 0): a pause instruction, and every 64 looks a
/// yield of the core, so that a thread with work runs (more threads than cores, other programs).
inline void spin_pause(int look) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
  if (look % 64 == 63) std::this_thread::yield();
}

/// A fixed set of threads (the caller counts as one) that run chunks of a range on request. One
/// caller at a time.
class WorkerPool {
 public:
  /// threads - 1 workers (threads clamped to [1, 64]), started now.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  [[nodiscard]] int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(begin, end) on contiguous chunks covering [0, n). The range is cut into up to 4
  /// chunks per thread that the threads take in turn, so a thread slowed by other work on its core
  /// takes fewer of them. The first exception of any chunk is rethrown after every thread has
  /// stopped; the chunks not yet started then are skipped.
  template <class F>
  void chunks(int n, F&& fn) {
    if (n <= 0) return;
    const int k = std::min(threads(), n);
    if (k == 1) {
      fn(0, n);
      return;
    }
    const int count = std::min(n, 4 * k);
    std::atomic<int> next{0};
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(k));
    const std::function<void(int)> job = [&](int worker) {
      try {
        for (int i = next++; i < count; i = next++) {
          fn(static_cast<int>(static_cast<long long>(n) * i / count),
             static_cast<int>(static_cast<long long>(n) * (i + 1) / count));
        }
      } catch (...) {
        errors[static_cast<std::size_t>(worker)] = std::current_exception();
        next = count;  // the others stop after their current chunk
      }
    };
    run(job, k);
    for (const auto& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }

 private:
  /// Runs job(0) here and job(i) on workers 1..k-1; returns when all have returned.
  void run(const std::function<void(int)>& job, int k);
  void work(int id);

  /// How long a wait spins before it sleeps: longer than the gaps between the calls of one
  /// stereo match, short enough that an idle pool costs nothing measurable.
  static constexpr std::chrono::microseconds kSpin{500};
  /// Spins until pred() holds or kSpin has passed; whether it holds.
  template <class P>
  static bool spin_until(P&& pred);

  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable wake_, done_;
  // Written with generation_ under m_, read under it.
  const std::function<void(int)>* job_ = nullptr;
  int wanted_ = 0;  // workers with id < wanted_ take part in the current generation
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> active_{0};  // workers of the current generation still running
  std::atomic<bool> stop_{false};
};

/// WorkerPool::chunks on `threads` threads started for this call.
template <class F>
void parallel_chunks(int n, int threads, F&& fn) {
  if (n <= 0) return;
  if (std::min(threads, n) <= 1) {
    fn(0, n);
    return;
  }
  WorkerPool pool(std::min(threads, n));
  pool.chunks(n, std::forward<F>(fn));
}

}  // namespace nav4d
