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
  std::unique_lock<std::mutex> lock(m_);
  done_.wait(lock, [&] { return active_ == 0; });
  job_ = nullptr;
}

void WorkerPool::work(int id) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(m_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (id >= wanted_) continue;
      job = job_;
    }
    (*job)(id);  // catches everything (WorkerPool::chunks)
    const std::lock_guard<std::mutex> lock(m_);
    if (--active_ == 0) done_.notify_one();
  }
}

}  // namespace nav4d
