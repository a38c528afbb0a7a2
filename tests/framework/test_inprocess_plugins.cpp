// In-process plugins (register_plugin, plugin_host.hpp): a descriptor the application makes
// itself, without a shared library, found by name by every host before its search path (what
// the Python package's plugins are; issue 15).
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "ramppi/config.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/plugin_host.hpp"
#include "ramppi/sdk/risk_samples.hpp"
#include "ramppi/sim/world.hpp"

namespace {

// The largest of the N risk costs: what the shipped worst_case returns.
ramppi::PluginStatus largest(const void*, const ramppi::RiskSamplesView* s, float* rho) {
  float m = s->count > 0 ? s->values[0] : 0.f;
  for (int i = 1; i < s->count; ++i) m = std::max(m, s->values[i]);
  *rho = m;
  return nullptr;
}
ramppi::PluginStatus no_params(void*) { return nullptr; }
ramppi::PluginStatus valid(const void*, const ramppi::ValidateContext*, const char** problem) {
  *problem = nullptr;
  return nullptr;
}

const ramppi::RiskOps kOps{&largest};
ramppi::PluginDescriptor descriptor(const char* name) {
  ramppi::PluginDescriptor d{};
  d.magic = ramppi::kPluginMagic;
  d.abi_version = ramppi::kPluginAbiVersion;
  d.kind = ramppi::PluginKind::Risk;
  d.name = name;
  d.doc = "the largest risk cost, registered in-process";
  d.version = "test";
  d.params_size = 0;
  d.params_align = 1;
  d.init_params = &no_params;
  d.validate_params = &valid;
  d.risk = &kOps;
  return d;
}

std::string config(const std::string& metric) {
  return R"(
[controller]
samples = 32
rollouts = 8
horizon = 10
dt_s = 0.1
lambda = 0.1
control_std = [0.6, 0.6]
u_min = [-1.5, -1.5]
u_max = [1.5, 1.5]
threads = 1
[controller.risk]
plugin = ")" +
         metric + R"("
bound = 0.05
penalty = 20.0
[dynamics]
plugin = "double_integrator"
[[cost]]
plugin = "quadratic"
target = [2.0, 0.0]
q = [1.0, 1.0]
[[cost]]
plugin = "obstacles"
weight = 10.0
[disturbance]
plugin = "gaussian"
std = [0.05, 0.05, 0.0, 0.0]
[world]
obstacles = [[0.5, 0.05, 0.1]]
)";
}

}  // namespace

TEST_CASE("an in-process risk plugin is named like a file plugin and gives its numbers") {
  static const ramppi::PluginDescriptor d = descriptor("inproc_largest");
  ramppi::register_plugin(d, "<test>");
  const auto listed = ramppi::registered_plugins();
  CHECK(std::any_of(listed.begin(), listed.end(),
                    [](const ramppi::LoadedPlugin& p) { return p.file == "<test>"; }));

  ramppi::Controller mine(ramppi::parse_world_config(config("inproc_largest")));
  ramppi::Controller ref(ramppi::parse_world_config(config("worst_case")));
  CHECK(mine.config().risk_metric.file() == "<test>");
  const std::vector<float> x = {0, 0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const auto a = mine.compute(x), b = ref.compute(x);
    CHECK(a == b);
  }
  CHECK(mine.diagnostics().risk == ref.diagnostics().risk);

  // A host finds it before its search path; asked for as another kind, it says so.
  ramppi::PluginHost host(std::vector<std::filesystem::path>{});
  CHECK(host.load("inproc_largest", ramppi::PluginKind::Risk).descriptor == &d);
  try {
    host.load("inproc_largest", ramppi::PluginKind::Cost);
    FAIL("expected a PluginError");
  } catch (const ramppi::PluginError& e) {
    CHECK(e.reason() == ramppi::PluginError::Reason::WrongKind);
    CHECK(std::string(e.what()).find("is a risk plugin, but a cost plugin is needed") !=
          std::string::npos);
  }

  // Unregistered: configs loaded later no longer find it.
  CHECK(ramppi::unregister_plugin("inproc_largest"));
  CHECK_FALSE(ramppi::unregister_plugin("inproc_largest"));
  CHECK_THROWS_WITH_AS(ramppi::parse_world_config(config("inproc_largest")),
                       doctest::Contains("risk plugin 'inproc_largest' not found"),
                       ramppi::ConfigError);
}

TEST_CASE("register_plugin refuses a descriptor the host could not use") {
  ramppi::PluginDescriptor bad = descriptor("inproc_bad");
  bad.abi_version = 99;
  CHECK_THROWS_AS(ramppi::register_plugin(bad), ramppi::PluginError);
  ramppi::PluginDescriptor no_ops = descriptor("inproc_noops");
  no_ops.risk = nullptr;
  CHECK_THROWS_WITH_AS(ramppi::register_plugin(no_ops), doctest::Contains("risk operations"),
                       ramppi::PluginError);
}
