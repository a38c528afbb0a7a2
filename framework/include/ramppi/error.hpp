// Errors for people: each says what was wrong, where, and what to do.
#pragma once
#include <stdexcept>
#include <string>

namespace ramppi {

// A config that cannot be used. what() is "file:line:column: key = value: problem".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A plugin that cannot be found or loaded, or is not what the config asked for; or one whose
// code threw in an operation (OpFailed: the message names the plugin, its file and the op).
class PluginError : public std::runtime_error {
 public:
  enum class Reason { NotFound, LoadFailed, NoDescriptor, AbiMismatch, WrongKind, BadParams, OpFailed };
  PluginError(Reason r, const std::string& msg) : std::runtime_error(msg), reason_(r) {}
  Reason reason() const { return reason_; }

 private:
  Reason reason_;
};

// The GPU backend is unavailable or a GPU call failed (names the call and the place).
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ramppi
