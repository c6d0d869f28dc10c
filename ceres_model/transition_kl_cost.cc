#include <algorithm>
#include <cmath>

#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/transition.h"
#include "ceres_model/transition_derivatives.h"

namespace switchdyn {

TransitionKlCost::TransitionKlCost(TransitionLayout layout, std::vector<const double*> lag_noise,
                                   const double* state_weight, double kl_weight, double negligible_weight)
    : layout_(layout), lag_noise_(std::move(lag_noise)), state_weight_(state_weight), kl_weight_(kl_weight),
      negligible_weight_(negligible_weight) {
  const int k = layout_.latent_dim();
  std::vector<int32_t>& sizes = *mutable_parameter_block_sizes();
  sizes.assign(2 + 2 * layout_.num_lags(), k);
  sizes.push_back(layout_.size());
  set_num_residuals(2 * k);
}

namespace {

// Per-thread scratch reused across evaluations (Ceres evaluates residual blocks from several
// threads): an allocation cache, not state; every field is overwritten before it is read.
struct Workspace {
  Eigen::MatrixXd samples, sample_by_log_sd;  // K x lags
  std::vector<const double*> lagged;
  TransitionDerivatives derivatives;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> by_input;  // 2K x K
  Eigen::VectorXd mean_slope, top_slope, own_slope;
  Eigen::MatrixXd by_moments;  // 2K x 2K
};

// Reparameterised lagged samples z~_j = m_j + e^{ls_j} eps_j into ws.samples, ws.lagged.
void sample_lags(int k, int lags, double const* const* p, const std::vector<const double*>& lag_noise, Workspace* ws) {
  ws->samples.resize(k, lags);
  ws->sample_by_log_sd.resize(k, lags);
  ws->lagged.resize(lags);
  for (int j = 0; j < lags; ++j) {
    const Eigen::Map<const Eigen::VectorXd> mean(p[2 + 2 * j], k), log_sd(p[3 + 2 * j], k), noise(lag_noise[j], k);
    ws->sample_by_log_sd.col(j) = log_sd.array().exp() * noise.array();
    ws->samples.col(j) = mean + ws->sample_by_log_sd.col(j);
    ws->lagged[j] = ws->samples.col(j).data();
  }
}

}  // namespace

bool TransitionKlCost::EvaluateWithFactoredWeights(double const* const* p, double* residuals,
                                                   FactoredWeightJacobian* by_weights) const {
  const int k = layout_.latent_dim(), lags = layout_.num_lags();
  thread_local Workspace ws;
  sample_lags(k, lags, p, lag_noise_, &ws);
  TransitionDerivatives& d = ws.derivatives;
  transition_with_derivatives(layout_, p[2 + 2 * lags], ws.lagged.data(), false, false, &d, by_weights);
  gaussian_kl_residuals(k, p[0], p[1], d.mean.data(), d.log_sd.data(), *state_weight_ * kl_weight_, residuals);
  // d r / d [mean; log sd]: the diagonal blocks of Evaluate's chain rule below.
  const double root_weight = std::sqrt(*state_weight_ * kl_weight_);
  ws.by_moments.setZero(2 * k, 2 * k);
  for (int i = 0; i < k; ++i) {
    ws.by_moments(i, i) = -root_weight * std::exp(-d.log_sd(i));
    ws.by_moments(i, k + i) = -residuals[i];
    ws.by_moments(k + i, k + i) = -2 * root_weight * excess_root_derivative(2 * (p[1][i] - d.log_sd(i)));
  }
  by_weights->left_multiply(ws.by_moments);
  return true;
}

bool TransitionKlCost::Evaluate(double const* const* p, double* residuals, double** jacobians) const {
  const int k = layout_.latent_dim(), lags = layout_.num_lags();
  const int weights_block = 2 + 2 * lags;
  if (*state_weight_ < negligible_weight_) {
    std::fill(residuals, residuals + num_residuals(), 0.0);
    for (int b = 0; jacobians && b < static_cast<int>(parameter_block_sizes().size()); ++b) {
      if (jacobians[b]) std::fill(jacobians[b], jacobians[b] + num_residuals() * parameter_block_sizes()[b], 0.0);
    }
    return true;
  }
  thread_local Workspace ws;
  sample_lags(k, lags, p, lag_noise_, &ws);
  bool want_inputs = false, want_weights = false;
  if (jacobians) {
    for (int b = 2; b < weights_block; ++b) want_inputs = want_inputs || jacobians[b];
    want_weights = jacobians[weights_block] != nullptr;
  }
  TransitionDerivatives& d = ws.derivatives;
  transition_with_derivatives(layout_, p[weights_block], ws.lagged.data(), want_inputs, want_weights, &d);

  const double root_weight = std::sqrt(*state_weight_ * kl_weight_);
  const double* m = p[0];
  const double* ls = p[1];
  gaussian_kl_residuals(k, m, ls, d.mean.data(), d.log_sd.data(), *state_weight_ * kl_weight_, residuals);
  if (!jacobians) return true;

  // d r / d mean and d r / d log sd of the transition are 2K x K but diagonal blocks:
  //   d r_i / d mu_i = mean_slope_i,  d r_i / d lsp_i = top_slope_i,  d r_{K+i} / d lsp_i = -own_slope_i,
  // and d r_{K+i} / d ls_i = own_slope_i. Each Jacobian below is formed row by row from them:
  // K x N work instead of a (2K x K) x (K x N) product.
  Eigen::VectorXd& mean_slope = ws.mean_slope;
  Eigen::VectorXd& top_slope = ws.top_slope;
  Eigen::VectorXd& own_slope = ws.own_slope;
  mean_slope.resize(k);
  top_slope.resize(k);
  own_slope.resize(k);
  for (int i = 0; i < k; ++i) {
    mean_slope(i) = -root_weight * std::exp(-d.log_sd(i));
    top_slope(i) = -residuals[i];
    own_slope(i) = 2 * root_weight * excess_root_derivative(2 * (ls[i] - d.log_sd(i)));
  }
  using RowJacobian = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  // Rows of d r / d x for a transition input x with d mu / d x = by_mu and d lsp / d x = by_lsp.
  auto chain = [&](const Eigen::MatrixXd& by_mu, const Eigen::MatrixXd& by_lsp, RowJacobian j) {
    for (int i = 0; i < k; ++i) {
      j.row(i) = mean_slope(i) * by_mu.row(i) + top_slope(i) * by_lsp.row(i);
      j.row(k + i) = -own_slope(i) * by_lsp.row(i);
    }
  };
  if (jacobians[0]) {
    RowJacobian j(jacobians[0], 2 * k, k);
    j.setZero();
    j.topRows(k).diagonal() = -mean_slope;
  }
  if (jacobians[1]) {
    RowJacobian j(jacobians[1], 2 * k, k);
    j.setZero();
    j.bottomRows(k).diagonal() = own_slope;
  }
  for (int lag = 0; lag < lags; ++lag) {
    if (!jacobians[2 + 2 * lag] && !jacobians[3 + 2 * lag]) continue;
    auto& by_input = ws.by_input;
    by_input.resize(2 * k, k);
    chain(d.mean_by_input[lag], d.log_sd_by_input[lag], RowJacobian(by_input.data(), 2 * k, k));
    if (jacobians[2 + 2 * lag]) RowJacobian(jacobians[2 + 2 * lag], 2 * k, k) = by_input;
    if (jacobians[3 + 2 * lag]) {
      RowJacobian(jacobians[3 + 2 * lag], 2 * k, k) = by_input * ws.sample_by_log_sd.col(lag).asDiagonal();
    }
  }
  // (the weight Jacobian is the cost of the transition solves)
  if (jacobians[weights_block]) {
    chain(d.mean_by_weights, d.log_sd_by_weights, RowJacobian(jacobians[weights_block], 2 * k, layout_.size()));
  }
  return true;
}

}  // namespace switchdyn
