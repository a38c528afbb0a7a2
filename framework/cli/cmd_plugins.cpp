#include <fmt/format.h>

#include <filesystem>

#include "commands.hpp"
#include "ramppi/error.hpp"
#include "ramppi/param_text.hpp"
#include "ramppi/plugin_host.hpp"

namespace ramppi::cli {

int cmd_plugins(const std::vector<std::string>& extra_dirs, const std::string& only) {
  PluginHost host;
  host.prepend_search_path({extra_dirs.begin(), extra_dirs.end()});
  // One plugin: the file a config naming it gets (the first on the search path), or its error.
  if (!only.empty()) {
    for (const auto& dir : host.search_path()) {
      const std::filesystem::path f = dir / fmt::format("ramppi_{}.so", only);
      std::error_code ec;
      if (!std::filesystem::exists(f, ec)) continue;
      try {
        host.load_file(f);
      } catch (const PluginError& e) {
        fmt::print(stderr, "error: {} (a config naming '{}' gets this error)\n", e.what(), only);
        return 3;
      }
      break;
    }
  }
  auto found = host.discover();
  fmt::print("plugin search path:\n");
  for (const auto& d : host.search_path()) fmt::print("  {}\n", d.string());
  for (PluginKind kind : {PluginKind::Dynamics, PluginKind::Cost, PluginKind::Noise, PluginKind::Risk}) {
    bool header = false;
    for (const LoadedPlugin* p : found.plugins) {
      const PluginDescriptor& d = *p->descriptor;
      if (d.kind != kind || (!only.empty() && only != d.name)) continue;
      if (!header) fmt::print("\n{} plugins\n", to_string(kind));
      header = true;
      fmt::print("\n  {}  ({})\n    {}\n", d.name, p->file.string(), d.doc);
      if (d.dynamics)
        fmt::print("    state ({}): {}   control ({}): {}\n", d.dynamics->state_dim,
                   d.dynamics->state_names, d.dynamics->control_dim, d.dynamics->control_names);
      PluginInstance defaults(*p);
      for (int i = 0; i < d.n_params; ++i) {
        const ParamSpec& s = d.params[i];
        std::string range = range_text(s.range);
        if (s.type == ParamType::Enum) range = fmt::format("one of {}", s.choices);
        fmt::print("    {:<22} {:<10} = {:<12} {:<6} {}{}\n", s.name, to_string(s.type),
                   param_value_text(s, defaults.params()), s.unit, s.doc,
                   range.empty() ? "" : fmt::format(" [{}]", range));
      }
    }
  }
  for (const auto& [file, msg] : found.failures) {
    if (!only.empty() && file.filename() != fmt::format("ramppi_{}.so", only)) continue;
    fmt::print(stderr, "\nwarning: skipped {}: {}\n", file.string(), msg);
  }
  return 0;
}

}  // namespace ramppi::cli
