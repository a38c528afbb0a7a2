// Limits that are checked (issue 20, point 6): every integer key as a 64-bit value before it is
// narrowed, every float key finite and within the float range, and the step count a duration
// derives: each a located ConfigError at the key, where before the value was cut to 32 bits
// (4294967297 read as 1), kept as inf, or turned into 0 simulated seconds with exit 0.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../../framework/sim/src/track_geometry.hpp"
#include "ramppi/config.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/track.hpp"
#include "ramppi/sim/world.hpp"

namespace fs = std::filesystem;

namespace {

// A double integrator without a track: line 8 is `controller` (control_std when empty), line 10
// `world`, line 12 `plant`, line 15 `run`.
std::string config(const std::string& controller, const std::string& world, const std::string& run,
                   const std::string& plant = "") {
  return fmt::format(R"([dynamics]
plugin = "double_integrator"
[controller]
samples = 8
horizon = 5
u_min = [-1.0, -1.0]
u_max = [1.0, 1.0]
{}
[world]
{}
[plant]
{}
initial_state = [0.0, 0.0, 0.0, 0.0]
[run]
{}
)",
                     controller.empty() ? "control_std = [1.0, 1.0]" : controller, world, plant,
                     run);
}

// The message of `load` (a loader of the file) on a temporary file of `text`, or "".
template <class Load>
std::string error_loading(const std::string& text, const char* name, Load load) {
  const fs::path file = fs::temp_directory_path() /
                        fmt::format("ramppi_test_limits_{}_{}.toml", name, getpid());
  std::ofstream(file) << text;
  std::string msg;
  try {
    load(file);
  } catch (const ramppi::ConfigError& e) {
    msg = e.what();
  }
  fs::remove(file);
  return msg;
}

// The message of loading `text` as a whole config (controller, world, plant, run), or "".
std::string error_of(const std::string& text) {
  return error_loading(text, "config", [](const fs::path& file) {
    const ramppi::ControllerConfig cc = ramppi::load_world_config(file);
    (void)ramppi::load_simulation_config(file, cc);
  });
}

// The message of loading a track file of `text`, or "".
std::string track_error(const std::string& text) {
  return error_loading(text, "track", [](const fs::path& file) { (void)ramppi::load_track(file); });
}

// A unit square and a stray point far out: the grid's cells mostly lie tens of metres from any
// segment, and each such cell's nearest-point search visits (d / bucket)^2 buckets.
const char* kStrayPoint = R"([track]
half_width_m = 0.2
spacing_m = 0.1
cell_m = 0.1
centreline = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [-150.0, 150.0]]
)";

struct Budget {  // the track search budget for one scope
  explicit Budget(long long steps) { ramppi::detail::set_track_search_budget(steps); }
  ~Budget() { ramppi::detail::set_track_search_budget(ramppi::detail::kDefaultTrackSearchBudget); }
};

}  // namespace

TEST_CASE("the base config of these cases loads") { CHECK(error_of(config("", "", "")) == ""); }

TEST_CASE("integers past 32 bits are refused as the 64-bit values they are, not cut to 1") {
  for (const char* key : {"laps", "warmup_laps", "log_every"}) {
    CAPTURE(key);
    const std::string msg = error_of(config("", "", fmt::format("{} = 4294967297", key)));
    CAPTURE(msg);
    CHECK(msg.find(".toml:15:") != std::string::npos);
    CHECK(msg.find(fmt::format(": run.{} = 4294967297: must be in [", key)) != std::string::npos);
  }
  const std::string threads = error_of(
      config("control_std = [1.0, 1.0]\nthreads = 4294967297", "", ""));
  CAPTURE(threads);
  CHECK(threads.find("controller.threads = 4294967297: must be in [0, 1024]") != std::string::npos);
}

TEST_CASE("run.goal: nan and inf are refused") {
  for (const char* v : {"nan", "inf", "-inf"}) {
    CAPTURE(v);
    const std::string msg = error_of(config("", "", fmt::format("goal = [1.0, {}]", v)));
    CAPTURE(msg);
    CHECK(msg.find("run.goal = ") != std::string::npos);
    CHECK(msg.find(":15:") != std::string::npos);
  }
}

TEST_CASE("every float key of [run]: inf and 1e39 (inf as a float) are refused at the key") {
  for (const char* key : {"goal_radius_m", "stall_timeout_s", "stall_min_progress_m",
                          "lap_lockout_s", "max_progress_speed_mps", "line_margin_m",
                          "max_off_track_m", "control_period_s", "duration_s"}) {
    for (const char* v : {"inf", "1e39", "nan"}) {
      CAPTURE(key);
      CAPTURE(v);
      const std::string msg = error_of(config("", "", fmt::format("{} = {}", key, v)));
      CAPTURE(msg);
      CHECK(msg.find(".toml:15:") != std::string::npos);
      CHECK(msg.find(fmt::format(": run.{} = ", key)) != std::string::npos);
    }
  }
}

TEST_CASE("controller.control_std and world.obstacles: inf and 1e39 are refused at the key") {
  for (const char* v : {"inf", "1e39"}) {
    CAPTURE(v);
    std::string msg = error_of(config(fmt::format("control_std = [1.0, {}]", v), "", ""));
    CAPTURE(msg);
    CHECK(msg.find(".toml:8:15: controller.control_std = ") != std::string::npos);
    msg = error_of(config("", fmt::format("obstacles = [[0.5, 0.5, {}]]", v), ""));
    CAPTURE(msg);
    CHECK(msg.find(".toml:10:13: world.obstacles = ") != std::string::npos);
    msg = error_of(config("", fmt::format("obstacles = [[{}, 0.5, 0.1]]", v), ""));
    CHECK(msg.find(".toml:10:13: world.obstacles = ") != std::string::npos);
  }
}

TEST_CASE("a duration whose plant steps overflow is refused, not run as 0 s with exit 0") {
  std::string msg = error_of(config("", "", "duration_s = 1e20"));
  CAPTURE(msg);
  CHECK(msg.find(".toml:15:14: run.duration_s = 1e+20: must be in (0, 10000000]") !=
        std::string::npos);
  // Within its own range (1e7 s), but 1e10 plant steps of 1 ms: the derived count is checked.
  msg = error_of(config("", "", "duration_s = 1e7", "dt_s = 0.001"));
  CAPTURE(msg);
  CHECK(msg.find("run.duration_s = ") != std::string::npos);
  CHECK(msg.find("is more than 2e9 plant steps of plant.dt_s = 0.001 s") != std::string::npos);
}

TEST_CASE("a track whose grid would take too long to fill is an error, not minutes of work") {
  // The default budget (1e9 steps, about 12 s on one core) lowered to 1e7 so that the refusal
  // comes in a fraction of a second here; the work per cell is the same.
  const Budget budget(10'000'000);
  const std::string msg = track_error(kStrayPoint);
  CAPTURE(msg);
  CHECK(msg.find("needs more than 1e+07 nearest-point search steps") != std::string::npos);
  CHECK(msg.find("check the coordinates for a stray point") != std::string::npos);
  // The same square without the stray point is well within it.
  std::string square = kStrayPoint;
  square.replace(square.find(", [-150.0, 150.0]"), 17, "");
  CHECK(track_error(square) == "");
}

TEST_CASE("a track thousands of metres long: the segment index stays small and queries exact") {
  // 2000 m x 40 m at 5 cm buckets would be 3.2e7 buckets (128 MB); the index uses larger ones.
  const ramppi::Track t = ramppi::make_track_from_centreline({0.f, 0.f, 2000.f, 0.f, 2000.f, 40.f,
                                                              0.f, 40.f},
                                                             {1.f}, 10.f, "long");
  const ramppi::detail::Poly& c = t.index->centre;
  CHECK(static_cast<double>(c.bnx) * c.bny <= 1.1 * ramppi::detail::Poly::kMaxBuckets);
  // Exact distance to the nearest side (closed form: the least of the four).
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{200, 3}, {7, 25}, {1999, 39}, {50, 20}, {1000, 0}}) {
    const auto h = c.nearest(x, y);
    const double exact = std::min({y, x, 2000 - x, 40 - y});
    CAPTURE(x);
    CAPTURE(y);
    CHECK(std::sqrt(h.d2) == doctest::Approx(exact).epsilon(1e-9));
  }
}
