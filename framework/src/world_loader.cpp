#include "world_loader.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ramppi/track.hpp"
#include "toml_reader.hpp"

namespace ramppi {

World WorldData::view() const {
  World w{};
  if (track) w.track = track->view();
  w.obstacles = obstacles.empty() ? nullptr : obstacles.data();
  w.n_obstacles = n_obstacles();
  return w;
}

namespace detail {

WorldData load_world(const toml::table& t, const std::string& source,
                     const std::filesystem::path& base_dir) {
  WorldData w;
  TableReader r(t, source, "world");
  if (auto file = r.get_string("track")) {
    std::filesystem::path p(*file);
    if (p.is_relative()) p = base_dir / p;
    try {
      w.track = std::make_shared<Track>(load_track(p));
    } catch (const ConfigError& e) {
      r.fail("track", e.what());
    }
  }
  size_t row = 0;
  if (auto obs = r.get_float_list("obstacles", &row)) {
    if (row != 3 || obs->size() % 3 != 0)
      r.fail("obstacles", "write obstacles as rows [[x, y, r], ...] (m)");
    for (size_t i = 0; i < obs->size(); ++i) {
      r.require(std::isfinite((*obs)[i]), "obstacles", "every value must be finite");
      if (i % 3 == 2) r.require((*obs)[i] > 0, "obstacles", "every radius must be > 0");
      w.obstacles.push_back(static_cast<float>((*obs)[i]));
    }
  }
  if (const toml::table* ro = r.get_table("random_obstacles")) {
    TableReader rr(*ro, source, "world.random_obstacles");
    if (!w.track) rr.fail_here("random obstacles are drawn on the track: set world.track first");
    const long long count = rr.int_or("count", 10);
    rr.require(count >= 0 && count <= 10000, "count", "must be in [0, 10000]");
    const double radius = rr.float_or("radius_m", 0.1);
    rr.require(radius > 0, "radius_m", "must be > 0");
    const long long seed = rr.int_or("seed", 1);
    rr.require(seed >= 0, "seed", "must be >= 0");
    const double spacing = rr.float_or("min_spacing_m", 4 * radius);
    rr.require(spacing >= 0, "min_spacing_m", "must be >= 0");
    const double clearance = rr.float_or("start_clearance_m", 1.0);
    rr.require(clearance >= 0, "start_clearance_m", "must be >= 0");
    const double margin = rr.float_or("lateral_margin_m", 0.0);
    rr.require(margin >= 0, "lateral_margin_m", "must be >= 0");
    rr.finish();
    try {
      auto drawn = random_obstacles(*w.track, static_cast<int>(count), static_cast<float>(radius),
                                    static_cast<unsigned long long>(seed),
                                    static_cast<float>(spacing), static_cast<float>(clearance),
                                    static_cast<float>(margin));
      w.obstacles.insert(w.obstacles.end(), drawn.begin(), drawn.end());
    } catch (const std::exception& e) {
      rr.fail_here(fmt::format("cannot place the obstacles: {}", e.what()));
    }
  }
  r.finish();
  return w;
}

}  // namespace detail
}  // namespace ramppi
