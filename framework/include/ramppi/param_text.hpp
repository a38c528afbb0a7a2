// Parameter values and ranges as text, for listings and summaries.
#pragma once
#include <string>

#include "sdk/plugin_abi.hpp"

namespace ramppi {

// The current value of one parameter in TOML syntax ("0.5", "\"rk4\"", "[1, 2]").
std::string param_value_text(const ParamSpec& spec, const void* params);
// "(0, 1)", ">= 0", ... ; empty when unconstrained.
std::string range_text(const ParamRange& range);

}  // namespace ramppi
