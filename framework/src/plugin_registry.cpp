// In-process plugins (plugin_host.hpp, register_plugin): one registry for the process.
#include "plugin_registry.hpp"

#include <fmt/format.h>

#include <map>
#include <mutex>

namespace ramppi {

namespace {

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, LoadedPlugin, std::less<>>& registry() {
  static auto* r = new std::map<std::string, LoadedPlugin, std::less<>>();  // outlives every host
  return *r;
}

}  // namespace

void register_plugin(const PluginDescriptor& d, const std::string& origin) {
  const std::string name = d.name ? d.name : "";
  if (d.magic != kPluginMagic)
    throw PluginError(PluginError::Reason::NoDescriptor,
                      fmt::format("{}: plugin '{}' is not a ramppi descriptor (bad magic 0x{:08x})",
                                  origin, name, d.magic));
  if (d.abi_version != kPluginAbiVersion)
    throw PluginError(PluginError::Reason::AbiMismatch,
                      fmt::format("{}: plugin '{}' has ABI version {} but this ramppi speaks version {}",
                                  origin, name, d.abi_version, kPluginAbiVersion));
  const bool ops_ok = (d.kind == PluginKind::Dynamics && d.dynamics) ||
                      (d.kind == PluginKind::Cost && d.cost) ||
                      (d.kind == PluginKind::Noise && d.noise) || (d.kind == PluginKind::Risk && d.risk);
  if (name.empty() || !d.init_params || !ops_ok)
    throw PluginError(PluginError::Reason::NoDescriptor,
                      fmt::format("{}: plugin '{}' needs a name, init_params and the {} operations",
                                  origin, name, to_string(d.kind)));
  std::lock_guard lock(registry_mutex());
  registry()[name] = LoadedPlugin{&d, origin};
}

bool unregister_plugin(std::string_view name) {
  std::lock_guard lock(registry_mutex());
  auto it = registry().find(name);
  if (it == registry().end()) return false;
  registry().erase(it);
  return true;
}

std::vector<LoadedPlugin> registered_plugins() {
  std::lock_guard lock(registry_mutex());
  std::vector<LoadedPlugin> out;
  for (const auto& [name, p] : registry()) out.push_back(p);
  return out;
}

namespace detail {

std::optional<LoadedPlugin> registered_plugin(std::string_view name) {
  std::lock_guard lock(registry_mutex());
  auto it = registry().find(name);
  if (it == registry().end()) return std::nullopt;
  return it->second;
}

}  // namespace detail

}  // namespace ramppi
