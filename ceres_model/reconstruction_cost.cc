#include "ceres_model/reconstruction_cost.h"

#include <cmath>
#include <cstring>

namespace switchdyn {

ReconstructionCost::ReconstructionCost(const double* x, int num_channels, int latent_dim, const double* noise,
                                       const double* obs_sd)
    : x_(x), n_(num_channels), k_(latent_dim), noise_(noise), obs_sd_(obs_sd) {
  set_num_residuals(noise_ ? n_ : n_ + n_ * k_);
  mutable_parameter_block_sizes()->assign({n_ * k_ + n_, k_, k_});
}

bool ReconstructionCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* w = parameters[0];
  const double* b = w + n_ * k_;
  const double* m = parameters[1];
  const double* ls = parameters[2];
  const double inv_sd = 1.0 / *obs_sd_;
  const int rows = num_residuals();
  const int emission_size = n_ * k_ + n_;
  double* j_w = jacobians ? jacobians[0] : nullptr;
  double* j_m = jacobians ? jacobians[1] : nullptr;
  double* j_ls = jacobians ? jacobians[2] : nullptr;
  if (j_w) std::memset(j_w, 0, sizeof(double) * rows * emission_size);
  if (j_m) std::memset(j_m, 0, sizeof(double) * rows * k_);
  if (j_ls) std::memset(j_ls, 0, sizeof(double) * rows * k_);

  double z[256], scale[256];  // K <= 256 (ModelConfig)
  for (int c = 0; c < k_; ++c) {
    scale[c] = std::exp(ls[c]);
    z[c] = noise_ ? m[c] + scale[c] * noise_[c] : m[c];
  }
  for (int r = 0; r < n_; ++r) {
    if (std::isnan(x_[r])) {
      residuals[r] = 0.0;
      continue;
    }
    const double* w_row = w + r * k_;
    double predicted = b[r];
    for (int c = 0; c < k_; ++c) predicted += w_row[c] * z[c];
    residuals[r] = (x_[r] - predicted) * inv_sd;
    if (j_w) {
      for (int c = 0; c < k_; ++c) j_w[r * emission_size + r * k_ + c] = -z[c] * inv_sd;
      j_w[r * emission_size + n_ * k_ + r] = -inv_sd;
    }
    if (j_m) {
      for (int c = 0; c < k_; ++c) j_m[r * k_ + c] = -w_row[c] * inv_sd;
    }
    if (j_ls && noise_) {
      for (int c = 0; c < k_; ++c) j_ls[r * k_ + c] = -w_row[c] * scale[c] * noise_[c] * inv_sd;
    }
  }
  if (noise_) return true;

  // Variance part of the analytic expectation: residual (r, c) = e^{ls_c} W_rc / sd.
  for (int r = 0; r < n_; ++r) {
    const bool observed = !std::isnan(x_[r]);
    for (int c = 0; c < k_; ++c) {
      const int row = n_ + r * k_ + c;
      if (!observed) {
        residuals[row] = 0.0;
        continue;
      }
      const double w_rc = w[r * k_ + c];
      residuals[row] = scale[c] * w_rc * inv_sd;
      if (j_w) j_w[row * emission_size + r * k_ + c] = scale[c] * inv_sd;
      if (j_ls) j_ls[row * k_ + c] = residuals[row];
    }
  }
  return true;
}

}  // namespace switchdyn
