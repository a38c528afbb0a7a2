// Reading config tables: TOML with exact types, positions in messages and unknown-key checks,
// for the framework's loader and for the libraries that read their own tables of the same file
// (the simulation's [world], [plant], [run]; the studies' [study]).
// Message shape (everywhere): "file:line:column: table.key = value: what is wrong. what to do".
#pragma once
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "ramppi/error.hpp"
#include "ramppi/plugin_host.hpp"

namespace ramppi {
struct DisturbanceSettings;  // config.hpp
}  // namespace ramppi

namespace ramppi::detail {

std::string where(const std::string& file, const toml::source_region& r);
std::string node_text(const toml::node& n);
// The closest of `known` to `key` (edit distance <= 2 or a common prefix), or "".
std::string closest(std::string_view key, const std::vector<std::string>& known);

// Parses TOML text; a syntax error becomes a ConfigError at its position.
toml::table parse_toml(std::string_view text, const std::string& file);
toml::table parse_toml_file(const std::string& file);

// Input files (configs, tracks, studies) are read only when they are regular files of at most
// input_file_limit() bytes: $RAMPPI_MAX_INPUT_MB (a whole number of MiB), default 16. A device
// such as /dev/zero, a folder or a file past the cap is a ConfigError naming the file and what
// it is; `what` names the kind of file ("config", "track", "study"). check_input_file only
// checks; read_input_file also reads (at most the cap, should the file grow meanwhile).
uint64_t input_file_limit();
void check_input_file(const std::string& file, const char* what = "config");
std::string read_input_file(const std::string& file, const char* what = "config");

class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string path);

  const toml::table& table() const { return table_; }
  const std::string& file() const { return file_; }
  std::string key_path(std::string_view key) const;

  bool has(std::string_view key) const { return table_.contains(key); }
  const toml::node* node(std::string_view key);  // marks the key as known

  // Exact types: a float key accepts a TOML float or integer (converted exactly);
  // an int key accepts only an integer; bool only a boolean; string only a string.
  std::optional<double> get_float(std::string_view key);
  std::optional<long long> get_int(std::string_view key);
  std::optional<bool> get_bool(std::string_view key);
  std::optional<std::string> get_string(std::string_view key);
  // A flat array of numbers; nested arrays of numbers are flattened row by row and
  // `rows`, when given, receives the row length (0 for a flat array).
  std::optional<std::vector<double>> get_float_list(std::string_view key, size_t* row = nullptr);
  const toml::table* get_table(std::string_view key);
  const toml::array* get_array(std::string_view key);

  double float_or(std::string_view key, double def) { return get_float(key).value_or(def); }
  long long int_or(std::string_view key, long long def) { return get_int(key).value_or(def); }
  bool bool_or(std::string_view key, bool def) { return get_bool(key).value_or(def); }
  std::string string_or(std::string_view key, std::string def) {
    return get_string(key).value_or(std::move(def));
  }

  // Range checks on a key already read (message quotes the value and the rule).
  void require(bool ok, std::string_view key, std::string_view rule);
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;
  [[noreturn]] void fail_here(std::string_view message) const;  // at the table itself

  // Marks keys as known without reading them (read elsewhere).
  void allow(std::initializer_list<std::string_view> keys);
  void allow(const std::vector<std::string>& keys);
  // Rejects every key not read or allowed, with a did-you-mean.
  void finish() const;

 private:
  const toml::table& table_;
  std::string file_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

// One disturbance table ([disturbance] or [plant.disturbance]) -> DisturbanceSettings:
// `plugin` names the noise plugin, `scale` is g (1 or state_dim numbers, default 1), the rest
// are the plugin's keys. Throws ConfigError at the offending key.
DisturbanceSettings read_disturbance(const toml::table& table, const std::string& source,
                                     const std::string& path, PluginHost& host,
                                     const ValidateContext& ctx);

}  // namespace ramppi::detail
