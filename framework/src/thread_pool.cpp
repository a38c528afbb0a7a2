#include "thread_pool.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace ramppi::detail {

namespace {
constexpr int kSpin = 20000;  // polls before sleeping: about 50 us with a pause each
inline void pause() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  shares_ = std::vector<Share>(static_cast<size_t>(threads));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> l(m_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run(int chunks, const std::function<void(int, int)>& fn) {
  if (workers_.empty() || chunks <= 1) {
    for (int c = 0; c < chunks; ++c) fn(c, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> l(m_);
    job_ = &fn;
    const int n = size();
    for (int w = 0; w < n; ++w) {
      shares_[w].next.store(static_cast<int>(static_cast<long long>(chunks) * w / n));
      shares_[w].end = static_cast<int>(static_cast<long long>(chunks) * (w + 1) / n);
    }
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  cv_.notify_all();
  run_chunks(fn, 0);
  for (int i = 0; i < kSpin && busy_.load(std::memory_order_acquire) != 0; ++i) pause();
  std::unique_lock<std::mutex> l(m_);
  done_cv_.wait(l, [this] { return busy_ == 0; });
  job_ = nullptr;
  if (error_) {
    std::exception_ptr e = std::move(error_);
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void ThreadPool::run_chunks(const std::function<void(int, int)>& fn, int worker) {
  const int n = size();
  for (int i = 0; i < n; ++i) {  // its own share first, then the others' in turn
    Share& share = shares_[(worker + i) % n];
    for (int c; (c = share.next.fetch_add(1)) < share.end;) {
      try {
        fn(c, worker);
      } catch (...) {
        // Hand out no more chunks: their results would be thrown away.
        for (Share& s : shares_) s.next.store(s.end);
        std::lock_guard<std::mutex> l(m_);
        if (!error_) error_ = std::current_exception();
      }
    }
  }
}

void ThreadPool::work(int worker) {
  unsigned seen = 0;
  for (;;) {
    const std::function<void(int, int)>* job;
    for (int i = 0; i < kSpin && !stop_.load(std::memory_order_acquire) &&
                    generation_.load(std::memory_order_acquire) == seen;
         ++i)
      pause();
    {
      std::unique_lock<std::mutex> l(m_);
      cv_.wait(l, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    run_chunks(*job, worker);
    {
      std::lock_guard<std::mutex> l(m_);
      if (--busy_ == 0) done_cv_.notify_one();
    }
  }
}

}  // namespace ramppi::detail
