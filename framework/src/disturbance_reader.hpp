// One disturbance table ([disturbance] or [plant.disturbance]) -> DisturbanceSettings:
// `plugin` names the noise plugin, `scale` is g (1 or state_dim numbers, default 1), the rest
// are the plugin's keys. Throws ConfigError at the offending key.
#pragma once
#include <string>

#include <toml++/toml.h>

#include "ramppi/config.hpp"

namespace ramppi::detail {

DisturbanceSettings read_disturbance(const toml::table& table, const std::string& source,
                                     const std::string& path, PluginHost& host,
                                     const ValidateContext& ctx);

}  // namespace ramppi::detail
