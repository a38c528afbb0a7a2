// A plugin that throws fails the iteration with a PluginError, never the process (issue 20,
// point 1): the exception is caught in the plugin's registered operation, crosses the ABI as a
// status, and the thread pool rethrows it only once no chunk runs any more.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "../../framework/src/thread_pool.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/plugin_host.hpp"

namespace fs = std::filesystem;
using ramppi::Controller;
using ramppi::PluginError;

namespace {

// The unicycle with a throwing risk metric (fixture throwing.cpp) at M samples, N rollouts.
std::string throwing_config(int samples, int threads, const std::string& risk_keys = "") {
  return fmt::format(R"(
plugin_path = ["{}"]
[dynamics]
plugin = "unicycle"
[controller]
samples = {}
rollouts = 4
horizon = 10
dt_s = 0.05
threads = {}
control_std = [0.5, 1.0]
u_min = [-1.0, -2.0]
u_max = [1.0, 2.0]
[controller.risk]
plugin = "throwing"
{}
[[cost]]
plugin = "quadratic"
target = [2.0, 1.0, 0.0]
q = [1.0, 1.0, 0.1]
[[risk_cost]]
plugin = "quadratic"
target = [2.0, 1.0, 0.0]
q = [1.0, 1.0, 0.1]
[disturbance]
plugin = "gaussian"
scale = [0.1, 0.1, 0.1]
)",
                     RAMPPI_FIXTURE_DIR, samples, threads, risk_keys);
}

// The message of the PluginError that compute() throws; fails the test when it throws none.
std::string compute_error(Controller& c, const std::vector<float>& x) {
  try {
    c.compute(x);
  } catch (const PluginError& e) {
    CHECK(e.reason() == PluginError::Reason::OpFailed);
    return e.what();
  }
  FAIL("expected a PluginError");
  return {};
}

}  // namespace

TEST_CASE("thread pool: a chunk that throws on the calling thread is rethrown after every worker stopped") {
  ramppi::detail::ThreadPool pool(8);
  const auto main_id = std::this_thread::get_id();
  std::atomic<int> running{0}, finished{0};
  std::vector<int> out(256, 0);
  bool threw = false;
  try {
    pool.run(256, [&](int c, int) {
      ++running;
      if (std::this_thread::get_id() == main_id) {
        --running;
        throw std::runtime_error("chunk on the calling thread");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      out[c] = 1;  // writes into the caller's memory: must be over when run() returns
      ++finished;
      --running;
    });
  } catch (const std::runtime_error& e) {
    threw = true;
    CHECK(std::string(e.what()) == "chunk on the calling thread");
    // Independent of the pool's own bookkeeping: no chunk is still inside fn.
    CHECK(running.load() == 0);
  }
  CHECK(threw);
  const int done_then = finished.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK(finished.load() == done_then);  // nothing ran on after run() returned
  CHECK(done_then < 256);               // the hand-out stopped early
  // The pool is still usable after a failed job.
  std::atomic<int> n{0};
  pool.run(64, [&](int, int) { ++n; });
  CHECK(n.load() == 64);
}

TEST_CASE("thread pool: a chunk that throws on a worker reaches the caller instead of std::terminate") {
  ramppi::detail::ThreadPool pool(8);
  const auto main_id = std::this_thread::get_id();
  std::atomic<int> running{0};
  bool threw = false;
  try {
    pool.run(512, [&](int, int) {
      ++running;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      const bool worker = std::this_thread::get_id() != main_id;
      --running;
      if (worker) throw std::logic_error("chunk on a worker");
    });
  } catch (const std::logic_error& e) {
    threw = true;
    CHECK(std::string(e.what()) == "chunk on a worker");
    CHECK(running.load() == 0);
  }
  CHECK(threw);
}

TEST_CASE("a risk plugin that throws on 8 worker threads (M 1024) fails the iteration with a PluginError") {
  Controller c = Controller::from_toml(throwing_config(1024, 8), "throwing.toml");
  const std::vector<float> x = {0.f, 0.f, 0.f};
  const std::vector<float> V0 = c.mean_sequence();
  const std::string m = compute_error(c, x);
  CAPTURE(m);
  CHECK(m.find("risk plugin 'throwing'") != std::string::npos);
  CHECK(m.find("ramppi_throwing.so") != std::string::npos);
  CHECK(m.find("failed in evaluate") != std::string::npos);
  CHECK(m.find("fixture: evaluate throws on purpose") != std::string::npos);
  // The failed iteration changed neither the mean sequence nor the iteration number.
  CHECK(c.iteration() == 0u);
  CHECK(c.mean_sequence() == V0);
  // The controller still works: again and again the same clean error, no crash.
  for (int i = 0; i < 5; ++i) CHECK(compute_error(c, x).find("failed in evaluate") != std::string::npos);
}

TEST_CASE("a risk plugin that throws on the calling thread alone (threads = 1) fails the same way") {
  Controller c = Controller::from_toml(throwing_config(64, 1), "throwing.toml");
  const std::string m = compute_error(c, {0.f, 0.f, 0.f});
  CHECK(m.find("risk plugin 'throwing'") != std::string::npos);
  CHECK(m.find("fixture: evaluate throws on purpose") != std::string::npos);
}

TEST_CASE("a plugin that throws something that is not a std::exception is reported too") {
  Controller c = Controller::from_toml(throwing_config(256, 4, "foreign = true"), "throwing.toml");
  const std::string m = compute_error(c, {0.f, 0.f, 0.f});
  CHECK(m.find("failed in evaluate: an exception that is not a std::exception") != std::string::npos);
}

TEST_CASE("the plugin throws for some samples only: still a failed iteration") {
  // First without throwing (above = 1e30: rho is the mean risk cost of each sample), then with
  // `above` at the median rho: the same samples (same seed), half of which now throw.
  Controller calm = Controller::from_toml(throwing_config(1024, 8, "above = 1e30"), "throwing.toml");
  calm.compute(std::vector<float>{0.f, 0.f, 0.f});
  std::vector<float> rho = calm.diagnostics().risk;
  std::sort(rho.begin(), rho.end());
  REQUIRE(rho.front() < rho.back());
  const float median = rho[rho.size() / 2];
  Controller c = Controller::from_toml(throwing_config(1024, 8, fmt::format("above = {:.9g}", median)),
                                       "throwing.toml");
  const std::string m = compute_error(c, {0.f, 0.f, 0.f});
  CHECK(m.find("failed in evaluate") != std::string::npos);
}

TEST_CASE("the convenience calls of PluginInstance report a throwing plugin as a PluginError") {
  ramppi::PluginHost host({RAMPPI_FIXTURE_DIR});
  const ramppi::PluginInstance p = host.instantiate("throwing", ramppi::PluginKind::Risk);
  const float v[3] = {1.f, 2.f, 3.f};
  CHECK_THROWS_WITH_AS(p.risk(v, nullptr, 3), doctest::Contains("failed in evaluate: fixture"), PluginError);
  const ramppi::PluginInstance q = host.instantiate("throwing", ramppi::PluginKind::Risk, "above = 10.0");
  CHECK(q.risk(v, nullptr, 3) == doctest::Approx(2.f));  // below `above`: the mean, no throw
}

TEST_CASE("ramppi bench with a throwing risk plugin exits non-zero and names the plugin") {
  const fs::path dir = fs::temp_directory_path() / fmt::format("ramppi_test_throwing_{}", getpid());
  fs::create_directories(dir);
  std::ofstream(dir / "throwing.toml") << throwing_config(1024, 8) << "[plant]\ninitial_state = [0.0, 0.0, 0.0]\n";
  const std::string cmd = fmt::format("{} bench {} --iterations 2 --warmup 0 2>&1", RAMPPI_CLI,
                                      (dir / "throwing.toml").string());
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  CAPTURE(out);
  REQUIRE(WIFEXITED(status));  // not a signal (std::terminate is SIGABRT)
  CHECK(WEXITSTATUS(status) == 3);
  CHECK(out.find("error: risk plugin 'throwing'") != std::string::npos);
  CHECK(out.find("failed in evaluate") != std::string::npos);
  fs::remove_all(dir);
}
