// The config of `ramppi run` and `ramppi bench`: the file with its --set overrides, then the
// command's own options (--backend, and what `adjust` changes), loaded with errors that name the
// --set they are about.
#include <fmt/format.h>

#include "ramppi/sim/world.hpp"
#include "commands.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/error.hpp"

namespace ramppi::cli {

CommandConfig load_command_config(const std::string& config, const std::vector<std::string>& sets,
                                  const std::string& backend, const std::filesystem::path& out_file,
                                  const std::function<void(ControllerConfig&)>& adjust) {
  CommandConfig c;
  // Read only a regular file within the size cap (not /dev/zero); the loaders read it after.
  detail::check_input_file(config, "config");
  c.path = config_with_overrides(config, sets, out_file);
  try {
    c.controller = load_world_config(c.path);
    if (!backend.empty()) {
      if (backend != "cpu" && backend != "cuda")
        throw ConfigError(fmt::format("--backend {}: must be cpu or cuda", backend));
      c.controller.settings.backend = backend == "cuda" ? BackendKind::cuda : BackendKind::cpu;
    }
    if (adjust) adjust(c.controller);
    c.simulation = load_simulation_config(c.path, c.controller);
  } catch (const ConfigError& e) {
    throw ConfigError(override_error_message(e.what(), c.path, sets));
  }
  return c;
}

}  // namespace ramppi::cli
