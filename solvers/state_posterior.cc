#include "solvers/state_posterior.h"

#include <cmath>
#include <vector>

namespace switchdyn {

Eigen::MatrixXd switch_probabilities(const GenerativeParams& params, const double* z_prev) {
  const int s = params.config.num_states, k = params.config.latent_dim;
  const bool recurrent = params.config.switching == SwitchType::kRecurrent;
  Eigen::MatrixXd p(s, s);
  for (int from = 0; from < s; ++from) {
    Eigen::VectorXd logits = Eigen::Map<const Eigen::VectorXd>(params.switch_bias[from].data(), s);
    if (recurrent) {
      logits += Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                    params.switch_weights[from].data(), s, k) *
                Eigen::Map<const Eigen::VectorXd>(z_prev, k);
    }
    const Eigen::VectorXd e = (logits.array() - logits.maxCoeff()).exp();
    p.row(from) = (e / e.sum()).transpose();
  }
  return p;
}

double transition_log_density(const GenerativeParams& params, int state, const double* z, const double* const* lagged) {
  return expected_transition_log_density(params, state, z, nullptr, lagged);
}

double expected_transition_log_density(const GenerativeParams& params, int state, const double* mean_z,
                                       const double* log_sd_z, const double* const* lagged) {
  const int k = params.config.latent_dim;
  std::vector<double> mean(k), log_sd(k);
  transition_moments(params.layout(), params.transition[state].data(), lagged, mean.data(), log_sd.data());
  double log_density = 0.0;
  for (int i = 0; i < k; ++i) {
    const double u = (mean_z[i] - mean[i]) * std::exp(-log_sd[i]);
    const double variance_ratio = log_sd_z ? std::exp(2 * (log_sd_z[i] - log_sd[i])) : 0.0;
    log_density += -0.5 * (u * u + variance_ratio) - log_sd[i] - 0.5 * std::log(2 * M_PI);
  }
  return log_density;
}

RowMatrix sample_latents(const VariationalParams& posterior, const RowMatrix& noise) {
  return posterior.mean + (posterior.log_sd.array().exp() * noise.array()).matrix();
}

void update_state_posteriors(const GenerativeParams& params, const RowMatrix& z, VariationalParams* posterior, int first,
                             int end) {
  const int s = params.config.num_states;
  const int t_end = end < 0 ? posterior->num_frames() : end;
  const int max_lag = params.config.max_lag();
  const auto& lags = params.config.lags;
  RowMatrix& q = posterior->state_prob;
  std::vector<const double*> lagged(lags.size());
  Eigen::VectorXd log_q(s);
  for (int t = first; t < t_end; ++t) {
    if (t == 0) {
      log_q = Eigen::Map<const Eigen::VectorXd>(params.initial_state_logits.data(), s);
    } else {
      const Eigen::VectorXd predictive = (q.row(t - 1) * switch_probabilities(params, z.row(t - 1).data())).transpose();
      log_q = predictive.array().max(1e-300).log();
    }
    if (t >= max_lag) {
      for (size_t j = 0; j < lags.size(); ++j) lagged[j] = z.row(t - lags[j]).data();
      for (int state = 0; state < s; ++state) {
        log_q(state) += expected_transition_log_density(params, state, posterior->mean.row(t).data(),
                                                        posterior->log_sd.row(t).data(), lagged.data());
      }
    }
    const Eigen::VectorXd e = (log_q.array() - log_q.maxCoeff()).exp();
    q.row(t) = (e / e.sum()).transpose();
  }
}

}  // namespace switchdyn
