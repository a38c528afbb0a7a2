// The one header a plugin includes: the whole ramppi plugin SDK.
#pragma once
#include "sdk/cost_plugin.hpp"
#include "sdk/dynamics_plugin.hpp"
#include "sdk/integrators.hpp"
#include "sdk/noise_plugin.hpp"
#include "sdk/philox.hpp"
#include "sdk/risk_plugin.hpp"
#include "sdk/world.hpp"
