// The simulation's side of a config file: the [world] table (a track file and obstacles, listed
// or drawn from a seed) read into the controller's WorldData, with the Track behind it kept for
// scoring and plots; [plant] and [run] are read by load_simulation_config (simulator.hpp).
#pragma once
#include <filesystem>
#include <memory>
#include <string>

#include "ramppi/config.hpp"
#include "ramppi/settings.hpp"
#include "ramppi/sim/track.hpp"

namespace ramppi {

// [world.random_obstacles] (declared in sim_settings.cpp).
struct RandomObstacleSettings {
  int count = 10;
  float radius_m = 0.1f;
  long long seed = 1;
  float min_spacing_m = -1.f;  // < 0: 4 radius_m
  float start_clearance_m = 1.f;
  float lateral_margin_m = 0.f;
  float passage_m = 0.f;  // 0: no passage kept
};
const Settings<RandomObstacleSettings>& random_obstacle_settings();

// What load_controller_config needs to read a config with [world], [plant] and [run].
ConfigExtensions world_config_extensions();
// load_controller_config(file, world_config_extensions()), parse_controller_config(...) likewise.
ControllerConfig load_world_config(const std::filesystem::path& file);
ControllerConfig parse_world_config(std::string_view toml_text,
                                    const std::string& source_name = "<text>",
                                    const std::filesystem::path& base_dir = ".");
// The Track behind a world that world_config_extensions() read; null when there is no track or
// the grid came from elsewhere.
std::shared_ptr<const Track> track_of(const WorldData& world);

// world.json: the track's centreline, walls, start/finish line and the obstacles, for plots.
std::string world_json(const WorldData& world);

}  // namespace ramppi
