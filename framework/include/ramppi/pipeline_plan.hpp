// What both backends derive from a config before the first iteration, computed once here:
// the factor and inverse of Sigma_eps, the number of samples around the mean, the initial
// mean sequence.
#pragma once
#include <vector>

#include "ramppi/config.hpp"

namespace ramppi {

struct PipelinePlan {
  int nu = 0;
  std::vector<float> chol;       // L with L L' = Sigma_eps, nu x nu row-major (eps = L z)
  std::vector<float> sigma_inv;  // Sigma_eps^-1, nu x nu row-major (the control cost)
  int with_mean = 0;             // samples m < with_mean sample around V; the rest around 0
  std::vector<float> initial_mean_sequence;  // [K][nu], u_init at every step
};

PipelinePlan make_pipeline_plan(const ControllerConfig& config);

}  // namespace ramppi
