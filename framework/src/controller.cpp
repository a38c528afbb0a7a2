#include "ramppi/controller.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/pipeline_plan.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ramppi {

Controller Controller::from_file(const std::filesystem::path& file,
                                 const ConfigExtensions& extensions) {
  detail::check_input_file(file.string(), "config");  // a regular file within the size cap
  return Controller(load_controller_config(file, extensions));
}

Controller Controller::from_toml(std::string_view text, const std::string& source_name,
                                 const ConfigExtensions& extensions) {
  return Controller(parse_controller_config(text, source_name, ".", extensions));
}

Controller::Controller(ControllerConfig config)
    : config_(std::make_unique<ControllerConfig>(std::move(config))) {
  // The same rules as the file loader's, for a config however it was made.
  if (config_->dynamics.valid()) finalize_settings(config_->settings, config_->control_dim());
  const std::string origin = config_->source.empty() ? std::string("C++") : config_->source.string();
  check_controller_config(*config_, origin);
  backend_ = config_->settings.backend == BackendKind::cuda ? make_cuda_backend(*config_)
                                                        : make_cpu_backend(*config_);
}

Controller::Controller(Controller&&) noexcept = default;
Controller& Controller::operator=(Controller&&) noexcept = default;
Controller::~Controller() = default;

std::vector<float> Controller::compute(std::span<const float> x) {
  if (static_cast<int>(x.size()) != state_dim())
    throw std::invalid_argument(fmt::format("Controller::compute: the state has {} values, the "
                                            "dynamics plugin '{}' has {} states",
                                            x.size(), config_->dynamics.name(), state_dim()));
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(
          fmt::format("Controller::compute: state component {} is {}: pass a finite state", i, x[i]));
  std::vector<float> u(control_dim());
  diag_fresh_ = false;
  // A plugin that fails throws PluginError out of iterate(); V and the iteration number stay
  // as they were (the CPU backend updates V only after every sample is done).
  backend_->iterate(x, iteration_, u);
  ++iteration_;
  return u;
}

void Controller::reset() {
  restart(make_pipeline_plan(*config_).initial_mean_sequence, 0);
}

void Controller::restart(std::span<const float> mean_sequence, unsigned iteration) {
  const size_t size = static_cast<size_t>(config_->settings.horizon) * control_dim();
  if (mean_sequence.size() != size)
    throw std::invalid_argument(fmt::format("Controller::restart: the mean sequence has {} values, "
                                            "horizon x controls is {}",
                                            mean_sequence.size(), size));
  backend_->reset(mean_sequence);
  iteration_ = iteration;
  diag_fresh_ = false;
}

const Diagnostics& Controller::diagnostics() {
  if (!diag_fresh_) {
    backend_->diagnostics(diag_);
    diag_fresh_ = true;
  }
  return diag_;
}

}  // namespace ramppi
