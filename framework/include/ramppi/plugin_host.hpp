// Finding and loading plugin shared libraries (Boost.DLL), and binding their parameters.
//
// A config names a plugin, e.g. "cvar"; the host looks for the file `ramppi_cvar.so` in,
// in order: the config's `plugin_path` entries, $RAMPPI_PLUGIN_PATH (colon-separated), then
// beside libramppi.so (<libdir>/../plugins for a build tree, <libdir>/ramppi/plugins for an
// install, so moved trees work), then the build tree and install prefix it was built for. Libraries stay
// loaded until the host is destroyed (in practice, process exit).
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "error.hpp"
#include "sdk/plugin_abi.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace ramppi {

struct LoadedPlugin {
  const PluginDescriptor* descriptor = nullptr;
  std::filesystem::path file;
};

// A plugin with one set of parameter values (the bytes of its Params struct).
class PluginInstance {
 public:
  PluginInstance() = default;
  explicit PluginInstance(const LoadedPlugin& plugin);  // defaults

  bool valid() const { return plugin_.descriptor != nullptr; }  // a plugin is loaded
  const PluginDescriptor& descriptor() const { return *plugin_.descriptor; }
  const std::filesystem::path& file() const { return plugin_.file; }
  const std::string& name() const { return name_; }
  const void* params() const { return params_.data(); }
  void* params() { return params_.data(); }
  size_t params_size() const { return params_.size(); }
  template <class P>
  P& as() { return *reinterpret_cast<P*>(params_.data()); }

  // Convenience calls for one-off use (tests, tools); the backends call the ops directly (and
  // pass their status to check_status). These throw PluginError when the plugin fails.
  float risk(const float* values, const float* peaks, int n) const;
  void sample_noise(int dim, int count, unsigned long long seed, unsigned purpose,
                    unsigned iteration, unsigned sample, unsigned rollout0, unsigned step,
                    float* w) const;
  void step(const float* x, const float* u, float dt, float* x_next) const;

 private:
  LoadedPlugin plugin_;
  std::string name_;
  std::vector<unsigned char> params_;  // aligned to 16 by construction (see plugin_host.cpp)
};

std::vector<std::filesystem::path> default_plugin_search_path();

// What a plugin operation returned: nothing when it succeeded, else throws PluginError
// (OpFailed) "<kind> plugin '<name>' (<file>) failed in <op>: <message>".
[[noreturn]] void throw_plugin_failure(const PluginInstance& plugin, const char* op,
                                       PluginStatus status);
inline void check_status(PluginStatus status, const PluginInstance& plugin, const char* op) {
  if (status) [[unlikely]]
    throw_plugin_failure(plugin, op, status);
}

// In-process plugins: descriptors an application registers itself, without a shared library
// (a C++ application's own plugin; the Python package's plugins written in Python). Every
// host finds a registered name before it searches its path for files; `origin` stands where
// a file name would ("<python>"). The descriptor must stay valid while any config uses it;
// registering a name again replaces it for configs loaded afterwards. Throws PluginError
// (AbiMismatch, NoDescriptor) for a descriptor the host could not use.
void register_plugin(const PluginDescriptor& descriptor, const std::string& origin = "<in-process>");
bool unregister_plugin(std::string_view name);  // false where no such name is registered
std::vector<LoadedPlugin> registered_plugins();

class PluginHost {
 public:
  explicit PluginHost(std::vector<std::filesystem::path> search_path = default_plugin_search_path());
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  // Prepends directories (e.g. the config's plugin_path).
  void prepend_search_path(const std::vector<std::filesystem::path>& dirs);
  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }

  // Throws PluginError (NotFound, LoadFailed, NoDescriptor, AbiMismatch, WrongKind).
  const LoadedPlugin& load(std::string_view name, PluginKind expected);
  // Loads a plugin file by path without a kind check (used by discover()). The file must be a
  // complete ELF shared object for this machine (checked before dlopen: PluginError LoadFailed
  // saying what the file is: unreadable, empty, not ELF, truncated, another type or machine).
  const LoadedPlugin& load_file(const std::filesystem::path& file);

  // Every plugin file on the search path (first occurrence of each name wins), and the
  // files that failed to load with their messages (a failure that comes before a good file of
  // the same name says so: configs get the failure).
  struct Discovery {
    std::vector<const LoadedPlugin*> plugins;
    std::vector<std::pair<std::filesystem::path, std::string>> failures;
  };
  Discovery discover();

  // Loads `name`, applies the parameter keys of `table` (all keys except `skip_keys`),
  // validates. `source` names the config file for messages. Throws ConfigError.
  PluginInstance instantiate(std::string_view name, PluginKind expected, const toml::table& table,
                             const std::vector<std::string>& skip_keys, const std::string& source,
                             const ValidateContext& ctx);
  // The same from TOML text holding only parameter keys, e.g. "alpha = 0.9".
  PluginInstance instantiate(std::string_view name, PluginKind expected,
                             std::string_view toml_params = "",
                             const ValidateContext& ctx = ValidateContext{0, 0});

 private:
  struct Library;
  std::vector<std::filesystem::path> search_path_;
  std::map<std::string, std::unique_ptr<Library>> libraries_;  // by canonical file path
  std::map<std::string, LoadedPlugin> loaded_;                 // by canonical file path
};

}  // namespace ramppi
