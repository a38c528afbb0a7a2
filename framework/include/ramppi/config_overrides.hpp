// Overrides of a config: dotted key paths into a TOML document ("controller.risk.alpha";
// "cost.1.weight" indexes [[cost]]) set, read or erased; `--set key=value` parsed; relative
// paths made absolute, so that a rewritten config loads from any folder. Used by studies
// (study.cpp) and by `--set` of `ramppi run` and `ramppi bench` (config_with_overrides).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace ramppi::detail {

// One override: a dotted path and its value (held in a one-key table, key "v").
struct Override {
  std::string path;
  toml::table holder;
  toml::source_region source;  // where the value was written (empty for --set)
  const toml::node& value() const { return *holder.get("v"); }
};
Override make_override(std::string path, const toml::node& value);

// "key=value" as --set takes it: the value as TOML if it parses as a TOML value, else the text
// as a string (controller.backend=cuda). Throws ConfigError where there is no key= part.
Override parse_override(const std::string& key_value);

std::vector<std::string> split_path(const std::string& path);  // "a.b.0" -> a, b, 0

// Sets `path` in `doc` to `value`, creating tables on the way; numeric parts index arrays.
// Errors name `where` (the study file, or the --set) and the path.
void set_path(toml::table& doc, const std::string& path, const toml::node& value,
              const std::string& where);
toml::node* get_path(toml::table& doc, const std::string& path);  // nullptr where absent
void erase_path(toml::table& doc, const std::string& path);        // a key of a table

// Resolves relative world.track and plugin_path entries against `dir`.
void absolutize(toml::table& doc, const std::filesystem::path& dir);

}  // namespace ramppi::detail
