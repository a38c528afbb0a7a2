// A fixed set of worker threads running chunks of a parallel loop. Results never depend on
// the number of threads: each chunk writes only its own outputs, and every random number
// comes from the counter-based generator.
#pragma once
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ramppi::detail {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // 0 = hardware concurrency
  ~ThreadPool();
  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(chunk, worker) for chunk in [0, chunks); worker in [0, size()). Blocks.
  void run(int chunks, const std::function<void(int, int)>& fn);

 private:
  void work(int worker);
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int chunks_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
};

}  // namespace ramppi::detail
