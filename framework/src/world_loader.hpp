// [world] -> WorldData: the track file and the obstacles (listed or drawn from a seed).
#pragma once
#include <filesystem>
#include <string>

#include <toml++/toml.h>

#include "ramppi/world_data.hpp"

namespace ramppi::detail {

WorldData load_world(const toml::table& world, const std::string& source,
                     const std::filesystem::path& base_dir);

}  // namespace ramppi::detail
