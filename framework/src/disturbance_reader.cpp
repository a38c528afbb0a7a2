#include "ramppi/config_reader.hpp"
#include "ramppi/config.hpp"

#include <fmt/format.h>

#include <cmath>


namespace ramppi::detail {

DisturbanceSettings read_disturbance(const toml::table& t, const std::string& source,
                                     const std::string& path, PluginHost& host,
                                     const ValidateContext& ctx) {
  TableReader r(t, source, path);
  auto name = r.get_string("plugin");
  if (!name)
    r.fail_here(fmt::format("[{}] needs plugin = \"<noise plugin name>\" (e.g. \"gaussian\")", path));
  const int nx = ctx.state_dim;
  DisturbanceSettings d;
  d.scale.assign(nx, 1.f);
  if (auto g = r.get_float_list("scale")) {
    if (g->size() == 1) d.scale.assign(nx, static_cast<float>((*g)[0]));
    else if (g->size() == static_cast<size_t>(nx)) d.scale.assign(g->begin(), g->end());
    else r.fail("scale", fmt::format("needs 1 or {} numbers (one per state component), got {}", nx, g->size()));
    for (float x : d.scale) r.require(std::isfinite(x), "scale", "must be finite");
  }
  try {
    d.noise = host.instantiate(*name, PluginKind::Noise, t, {"plugin", "scale"}, source, ctx);
  } catch (const PluginError& e) {
    r.fail("plugin", e.what());
  }
  return d;
}

}  // namespace ramppi::detail
