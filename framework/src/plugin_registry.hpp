// The in-process plugins of register_plugin (plugin_host.hpp), as the host looks them up.
#pragma once
#include <optional>
#include <string_view>

#include "ramppi/plugin_host.hpp"

namespace ramppi::detail {

std::optional<LoadedPlugin> registered_plugin(std::string_view name);

}  // namespace ramppi::detail
