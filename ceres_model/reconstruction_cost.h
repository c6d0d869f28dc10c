#pragma once
// Masked reconstruction term of the ELBO for one frame and one channel group:
// -E_q[log N(x_t | W z_t + b, sd^2 I)] over the observed channels, up to a constant.
// Two estimators of the expectation:
//  - analytic (default): E||x - W z - b||^2 = ||x - W m - b||^2 + sum_k v_k ||W_k||^2, exact;
//    residuals (x_d - W_d m - b_d)/sd and e^{ls_k} W_dk / sd;
//  - sampled: the reparameterised sample z = m + e^{ls} eps; residuals (x_d - W_d z - b_d)/sd.
// Missing channels (NaN) contribute zero residuals and zero Jacobians.
// Parameter blocks: [emission group (n K + n), mean_t (K), log_sd_t (K)]. Analytic Jacobians,
// because the term is linear in each block (and it is the hottest cost).

#include <ceres/cost_function.h>

namespace switchdyn {

class ReconstructionCost : public ceres::CostFunction {
 public:
  // x: the group's n observed values (NaN = missing); noise: eps_t (K) or nullptr for the
  // analytic expectation; obs_sd: read at every evaluation, so it can change between solves.
  ReconstructionCost(const double* x, int num_channels, int latent_dim, const double* noise, const double* obs_sd);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const double* x_;
  int n_, k_;
  const double* noise_;
  const double* obs_sd_;
};

}  // namespace switchdyn
