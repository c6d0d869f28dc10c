#include "solvers/variational/elbo.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "ceres_model/kl_terms.h"
#include "ceres_model/transition.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {

ElboTerms& ElboTerms::operator+=(const ElboTerms& other) {
  reconstruction += other.reconstruction;
  categorical_kl += other.categorical_kl;
  gaussian_kl += other.gaussian_kl;
  observed += other.observed;
  return *this;
}

std::string ElboTerms::brief() const {
  char text[160];
  std::snprintf(text, sizeof text, "ELBO %.6g (reconstruction %.6g, categorical KL %.4g, Gaussian KL %.4g)", elbo(),
                reconstruction, categorical_kl, gaussian_kl);
  return text;
}

namespace {

double reconstruction_term(const GenerativeParams& params, const RowMatrix& data, const VariationalParams& q, int t,
                           const Eigen::MatrixXd& w, const Eigen::VectorXd& b, long* observed) {
  const double var = params.obs_sd * params.obs_sd;
  const Eigen::VectorXd m = q.mean.row(t).transpose();
  const Eigen::VectorXd v = (2.0 * q.log_sd.row(t).array()).exp().transpose();
  double sum = 0.0;
  for (int d = 0; d < params.num_channels; ++d) {
    const double x = data(t, d);
    if (std::isnan(x)) continue;
    const double residual = x - w.row(d).dot(m) - b(d);
    const double expected_sq = residual * residual + w.row(d).array().square().matrix().dot(v);
    sum += -0.5 * std::log(2 * M_PI * var) - 0.5 * expected_sq / var;
    ++*observed;
  }
  return sum;
}

double latent_kl_term(const GenerativeParams& params, const VariationalParams& q, const RowMatrix& z, int t) {
  const ModelConfig& c = params.config;
  const int k = c.latent_dim;
  const double* m = q.mean.row(t).data();
  const double* ls = q.log_sd.row(t).data();
  if (t < c.max_lag()) {
    const double* prior = params.initial_latent[t].data();
    return gaussian_kl(k, m, ls, prior, prior + k);
  }
  std::vector<const double*> lagged;
  for (int lag : c.lags) lagged.push_back(z.row(t - lag).data());
  std::vector<double> mu(k), log_sd(k);
  double sum = 0.0;
  for (int s = 0; s < c.num_states; ++s) {
    transition_moments(params.layout(), params.transition[s].data(), lagged.data(), mu.data(), log_sd.data());
    sum += q.state_prob(t, s) * gaussian_kl(k, m, ls, mu.data(), log_sd.data());
  }
  return sum;
}

double state_kl_term(const GenerativeParams& params, const VariationalParams& q, const RowMatrix& z, int t) {
  const int s = params.config.num_states;
  if (s == 1) return 0.0;
  const double* q_t = q.state_prob.row(t).data();
  if (t == 0) return categorical_kl(s, q_t, params.initial_state_logits.data());
  const Eigen::MatrixXd p = switch_probabilities(params, z.row(t - 1).data());
  double sum = 0.0;
  for (int from = 0; from < s; ++from) {
    const Eigen::VectorXd log_p = p.row(from).transpose().array().max(1e-300).log();
    sum += q.state_prob(t - 1, from) * categorical_kl(s, q.state_given_previous(t, from), log_p.data());
  }
  return sum;
}

}  // namespace

ElboTerms evaluate_elbo(const GenerativeParams& params, const RowMatrix& data, const VariationalParams& q,
                        const RowMatrix& z, int first, int end) {
  const int t_end = end < 0 ? q.num_frames() : end;
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  ElboTerms terms;
  for (int t = first; t < t_end; ++t) {
    terms.reconstruction += reconstruction_term(params, data, q, t, w, b, &terms.observed);
    terms.gaussian_kl += latent_kl_term(params, q, z, t);
    terms.categorical_kl += state_kl_term(params, q, z, t);
  }
  return terms;
}

}  // namespace switchdyn
