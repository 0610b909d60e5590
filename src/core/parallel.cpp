/// @file
/// @brief WorkerPool: threads that wait for chunks of work.
#include "nav4d/core/parallel.hpp"

namespace nav4d {

WorkerPool::WorkerPool(int threads) {
  const int k = std::clamp(threads, 1, 64);
  workers_.reserve(static_cast<std::size_t>(k - 1));
  for (int i = 1; i < k; ++i) workers_.emplace_back([this, i] { work(i); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

template <class P>
bool WorkerPool::spin_until(P&& pred) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    if (pred()) return true;
    if (i % 64 == 63 && std::chrono::steady_clock::now() >= until) return pred();
    spin_pause(i);
  }
}

void WorkerPool::run(const std::function<void(int)>& job, int k) {
  {
    const std::lock_guard<std::mutex> lock(m_);
    job_ = &job;
    wanted_ = k;
    active_ = k - 1;
    ++generation_;
  }
  wake_.notify_all();
  job(0);
  const bool soon = spin_until([&] { return active_.load() == 0; });
  std::unique_lock<std::mutex> lock(m_);
  if (!soon) done_.wait(lock, [&] { return active_.load() == 0; });
  job_ = nullptr;
}

void WorkerPool::work(int id) {
  std::uint64_t seen = 0;
  for (;;) {
    const auto called = [&] { return stop_.load() || generation_.load() != seen; };
    const bool soon = spin_until(called);
    const std::function<void(int)>* job = nullptr;
    {
      // The call's job and size read under the lock they were written under: a consistent
      // snapshot even when this worker sits a call out and the caller has begun the next.
      std::unique_lock<std::mutex> lock(m_);
      if (!soon) wake_.wait(lock, called);
      if (stop_) return;
      seen = generation_;
      if (id >= wanted_) continue;
      job = job_;
    }
    (*job)(id);  // catches everything (WorkerPool::chunks)
    if (--active_ == 0) {
      // Under the lock: the caller tests active_ under it before it sleeps.
      const std::lock_guard<std::mutex> lock(m_);
      done_.notify_one();
    }
  }
}

}  // namespace nav4d
