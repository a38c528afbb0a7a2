// `ramppi config --schema`: every declared setting, as docs/config.md's generated tables.
#include <fmt/format.h>

#include "commands.hpp"
#include "ramppi/settings.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/study/study.hpp"

namespace ramppi::cli {

std::string settings_schema_markdown() {
  std::vector<const SettingsSchema*> all = framework_settings();
  for (const SettingsSchema* s : simulation_settings()) all.push_back(s);
  all.push_back(&study_settings());
  std::string o;
  for (const SettingsSchema* s : all) o += s->markdown() + "\n";
  return o;
}

int cmd_config(bool schema) {
  if (!schema) {
    for (const SettingsSchema* s : framework_settings()) fmt::print("[{}]: {}\n", s->table(), fmt::join(s->keys(), ", "));
    for (const SettingsSchema* s : simulation_settings()) fmt::print("[{}]: {}\n", s->table(), fmt::join(s->keys(), ", "));
    fmt::print("[{}]: {}\n", study_settings().table(), fmt::join(study_settings().keys(), ", "));
    fmt::print("(ramppi config --schema prints their types, units, ranges, defaults and meanings)\n");
    return 0;
  }
  fmt::print("{}", settings_schema_markdown());
  return 0;
}

}  // namespace ramppi::cli
