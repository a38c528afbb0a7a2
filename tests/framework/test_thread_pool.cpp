// The CPU backend's thread pool (framework/src/thread_pool.hpp): every chunk runs once, on a
// worker index within size(), for chunk counts below, at and above the thread count; a thread's
// own share first; a thread that falls behind gets help with its share. (Its errors are in
// test_plugin_faults.cpp.)
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "thread_pool.hpp"

TEST_CASE("thread pool: every chunk runs exactly once, for any chunk and thread count") {
  for (const int threads : {1, 2, 3, 8}) {
    ramppi::detail::ThreadPool pool(threads);
    REQUIRE(pool.size() == threads);
    for (const int chunks : {0, 1, 2, 5, 7, 8, 64, 1000}) {
      CAPTURE(threads);
      CAPTURE(chunks);
      std::vector<std::atomic<int>> runs(static_cast<size_t>(chunks));
      std::atomic<int> bad_worker{0};
      for (int call = 0; call < 3; ++call)
        pool.run(chunks, [&](int c, int w) {
          ++runs[c];
          if (w < 0 || w >= threads) ++bad_worker;
        });
      for (int c = 0; c < chunks; ++c) CHECK(runs[c].load() == 3);
      CHECK(bad_worker.load() == 0);
    }
  }
}

TEST_CASE("thread pool: the caller starts on its own share, and others help when it is slow") {
  // 4 threads, 64 chunks: the caller's share is chunks 0-15. Its first chunk sleeps 200 ms;
  // the workers' chunks take no time, so they finish their shares and take the rest of the
  // caller's: chunks 1-15 run on other threads.
  ramppi::detail::ThreadPool pool(4);
  const auto caller = std::this_thread::get_id();
  std::vector<int> worker_of(64, -1);
  std::vector<std::thread::id> thread_of(64);
  pool.run(64, [&](int c, int w) {
    worker_of[c] = w;
    thread_of[c] = std::this_thread::get_id();
    if (c == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  });
  CHECK(worker_of[0] == 0);  // the caller is worker 0 and starts at its share's first chunk
  CHECK(thread_of[0] == caller);
  int helped = 0;
  for (int c = 1; c < 16; ++c) helped += thread_of[c] != caller;
  CHECK(helped == 15);
}
