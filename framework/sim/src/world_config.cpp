#include "ramppi/sim/world.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ramppi/sim/track.hpp"
#include "ramppi/config_reader.hpp"

namespace ramppi {

namespace {

using detail::TableReader;

WorldData read_world(const toml::table& t, const std::string& source,
                     const std::filesystem::path& base_dir) {
  WorldData w;
  std::shared_ptr<const Track> track;
  TableReader r(t, source, "world");
  if (auto file = r.get_string("track")) {
    std::filesystem::path p(*file);
    if (p.is_relative()) p = base_dir / p;
    try {
      track = std::make_shared<Track>(load_track(p));
      w.track = track;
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
    if (!track) rr.fail_here("random obstacles are drawn on the track: set world.track first");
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
      auto drawn = random_obstacles(*track, static_cast<int>(count), static_cast<float>(radius),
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

}  // namespace

ConfigExtensions world_config_extensions() {
  ConfigExtensions e;
  e.read_world = read_world;
  e.other_tables = {"plant", "run"};
  return e;
}

ControllerConfig load_world_config(const std::filesystem::path& file) {
  return load_controller_config(file, world_config_extensions());
}

ControllerConfig parse_world_config(std::string_view text, const std::string& source,
                                    const std::filesystem::path& base_dir) {
  return parse_controller_config(text, source, base_dir, world_config_extensions());
}

std::shared_ptr<const Track> track_of(const WorldData& world) {
  return std::dynamic_pointer_cast<const Track>(world.track);
}

}  // namespace ramppi
