// A fixed set of worker threads running chunks of a parallel loop. Results never depend on
// the number of threads: each chunk writes only its own outputs, and every random number
// comes from the counter-based generator.
//
// Errors: a chunk that throws (on a worker or on the calling thread) stops the hand-out of
// further chunks; run() waits until every thread has left the job, then rethrows the first
// exception caught. So no chunk runs once run() has returned, normally or by throwing, and the
// caller may free what the chunks use.
//
// Hand-out: thread w (the caller is 0) first runs the chunks of its own share, the w-th of
// size() equal contiguous ranges, then takes the chunks left in the others' shares. So while
// the threads keep pace, a chunk runs on the same thread in every call and the outputs it
// writes stay in that core's cache (handed out in turn, a chunk's outputs moved between the
// cores each iteration: with the unicycle's 1.6 MB of sampled controls 2 threads gave 1.2x of
// 1 instead of 1.9x where the host placed the two vCPUs far apart; docs/benchmarks.md); a
// thread that falls behind still gets help.
//
// Waiting: a worker, and the caller waiting for the workers, first spin for about 50 us
// (kSpin polls with a pause) before they sleep on a condition variable, so the several short
// parallel loops of one controller iteration do not each pay a thread wake-up (tens of us on
// a VM); a pool with no work sleeps.
#pragma once
#include <atomic>
#include <condition_variable>
#include <exception>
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
  // Calls fn(chunk, worker) for chunk in [0, chunks); worker in [0, size()). Blocks; rethrows
  // the first exception of a chunk once no chunk runs any more (the other chunks may not run).
  void run(int chunks, const std::function<void(int, int)>& fn);

 private:
  void work(int worker);
  void run_chunks(const std::function<void(int, int)>& fn, int worker);
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  // Each thread's share of the chunks: its next chunk and the end (one cache line each).
  struct alignas(64) Share {
    std::atomic<int> next{0};
    int end = 0;
  };
  std::vector<Share> shares_;
  std::atomic<int> busy_{0};             // written under m_; read without it while spinning
  std::atomic<unsigned> generation_{0};  // likewise
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;  // the first exception of this job, under m_
};

}  // namespace ramppi::detail
