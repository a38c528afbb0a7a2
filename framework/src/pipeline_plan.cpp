#include "ramppi/pipeline_plan.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

namespace ramppi {

PipelinePlan make_pipeline_plan(const ControllerConfig& c) {
  const ControllerSettings& s = c.settings;
  PipelinePlan p;
  const int nu = p.nu = c.control_dim();
  Eigen::MatrixXd S(nu, nu);
  for (int i = 0; i < nu * nu; ++i) S(i / nu, i % nu) = s.control_cov[i];
  const Eigen::MatrixXd L = S.llt().matrixL();
  const Eigen::MatrixXd Si = S.inverse();
  p.chol.resize(nu * nu);
  p.sigma_inv.resize(nu * nu);
  for (int i = 0; i < nu * nu; ++i) {
    p.chol[i] = static_cast<float>(L(i / nu, i % nu));
    p.sigma_inv[i] = static_cast<float>(Si(i / nu, i % nu));
  }
  p.with_mean = static_cast<int>(std::ceil((1.0 - s.eta) * s.samples - 1e-9));
  p.initial_mean_sequence.resize(static_cast<size_t>(s.horizon) * nu);
  for (int k = 0; k < s.horizon; ++k)
    for (int j = 0; j < nu; ++j) p.initial_mean_sequence[k * nu + j] = s.u_init[j];
  return p;
}

}  // namespace ramppi
