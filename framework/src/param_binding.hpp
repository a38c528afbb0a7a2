// Writing TOML values into a plugin's parameter block, driven by its ParamSpec table.
#pragma once
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ramppi/param_text.hpp"
#include "ramppi/plugin_host.hpp"

namespace ramppi::detail {

// Applies every key of `table` except `skip_keys` to `inst`: unknown keys are rejected with a
// did-you-mean over the plugin's parameter names, types are exact, ranges are checked, then
// the plugin's own validate() runs. Throws ConfigError ("file:line:col: key = value: ...").
void bind_params(PluginInstance& inst, const toml::table& table,
                 const std::vector<std::string>& skip_keys, const std::string& source,
                 const ValidateContext& ctx);

}  // namespace ramppi::detail
