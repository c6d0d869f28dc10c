#include "ceres_model/categorical_kl_cost.h"

#include <algorithm>

namespace switchdyn {

RecurrentStateKlCost::RecurrentStateKlCost(const RecurrentSwitchInputs& in) : in_(in) {
  *mutable_parameter_block_sizes() = {in.latent_dim, in.latent_dim, in.num_states * in.latent_dim, in.num_states};
  set_num_residuals(1);
}

bool RecurrentStateKlCost::Evaluate(double const* const* p, double* residuals, double** jacobians) const {
  const double* mean = p[0];
  const double* log_sd = p[1];
  const double* phi = p[2];
  const double* bias = p[3];
  const int s = in_.num_states, k = in_.latent_dim;
  const double* q = in_.q;
  // Per-thread scratch (Ceres evaluates from several threads): overwritten before it is read.
  thread_local std::vector<double> z, spread, logits;
  z.resize(k);
  spread.resize(k);
  logits.resize(s);
  for (int i = 0; i < k; ++i) {
    spread[i] = std::exp(log_sd[i]) * in_.noise[i];
    z[i] = mean[i] + spread[i];
  }
  for (int r = 0; r < s; ++r) {
    double sum = bias[r];
    for (int c = 0; c < k; ++c) sum += phi[r * k + c] * z[c];
    logits[r] = sum;
  }
  const double raw_kl = categorical_kl(s, q, logits.data());
  const double kl = std::max(raw_kl, 0.0);
  const double scale = 2.0 * *in_.weight * in_.kl_weight;
  const double r = std::sqrt(scale * kl + kCategoricalResidualFloor);
  residuals[0] = r;
  if (!jacobians) return true;

  // d r / d logits = (w beta / r) g, zero where the KL was clamped at 0 (round-off only).
  const double top = *std::max_element(logits.begin(), logits.end());
  double sum_exp = 0.0, mass = 0.0;
  for (int i = 0; i < s; ++i) sum_exp += std::exp(logits[i] - top);
  for (int i = 0; i < s; ++i) mass += q[i] > 0.0 ? q[i] : 0.0;
  const double factor = raw_kl > 0.0 ? 0.5 * scale / r : 0.0;
  thread_local std::vector<double> by_logit;
  by_logit.resize(s);
  for (int i = 0; i < s; ++i) by_logit[i] = factor * (mass * std::exp(logits[i] - top) / sum_exp - std::max(q[i], 0.0));
  if (jacobians[0] || jacobians[1]) {
    for (int c = 0; c < k; ++c) {
      double by_z = 0.0;
      for (int row = 0; row < s; ++row) by_z += by_logit[row] * phi[row * k + c];
      if (jacobians[0]) jacobians[0][c] = by_z;
      if (jacobians[1]) jacobians[1][c] = by_z * spread[c];
    }
  }
  if (jacobians[2]) {
    for (int row = 0; row < s; ++row) {
      for (int c = 0; c < k; ++c) jacobians[2][row * k + c] = by_logit[row] * z[c];
    }
  }
  if (jacobians[3]) std::copy(by_logit.begin(), by_logit.end(), jacobians[3]);
  return true;
}

}  // namespace switchdyn
