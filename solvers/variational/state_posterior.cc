#include "solvers/variational/state_posterior.h"

#include <cmath>
#include <vector>

#include "ceres_model/transition.h"
#include "datasets/errors.h"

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

namespace {

// log phi_t(s): the latent factor of frame t (0 before the lags reach back).
Eigen::VectorXd log_latent_factor(const GenerativeParams& params, const RowMatrix& z, const VariationalParams& q, int t) {
  const int s = params.config.num_states;
  if (q.state_evidence.cols() == s && q.state_evidence.rows() == q.num_frames()) return q.state_evidence.row(t).transpose();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(s);
  if (t < params.config.max_lag()) return out;
  std::vector<const double*> lagged;
  for (int lag : params.config.lags) lagged.push_back(z.row(t - lag).data());
  for (int state = 0; state < s; ++state) {
    out(state) = expected_transition_log_density(params, state, q.mean.row(t).data(), q.log_sd.row(t).data(),
                                                 lagged.data());
  }
  return out;
}

Eigen::VectorXd normalized(const Eigen::VectorXd& v) { return v / v.sum(); }

// q(s_t | s_{t-1} = s') = q(s_t) for every s': frame t independent of the frame before.
void set_independent_of_previous(VariationalParams* posterior, int t) {
  const long s = posterior->state_prob.cols();
  for (long from = 0; from < s; ++from) posterior->state_transition.row(t).segment(from * s, s) = posterior->state_prob.row(t);
}

}  // namespace

void update_state_posteriors(const GenerativeParams& params, const RowMatrix& z, VariationalParams* posterior, int first,
                             int end) {
  const int s = params.config.num_states;
  const int t_end = end < 0 ? posterior->num_frames() : end;
  RowMatrix& q = posterior->state_prob;
  Eigen::VectorXd log_q(s);
  for (int t = first; t < t_end; ++t) {
    if (t == 0) {
      log_q = Eigen::Map<const Eigen::VectorXd>(params.initial_state_logits.data(), s);
    } else {
      const Eigen::VectorXd predictive = (q.row(t - 1) * switch_probabilities(params, z.row(t - 1).data())).transpose();
      log_q = predictive.array().max(1e-300).log();
    }
    log_q += log_latent_factor(params, z, *posterior, t);
    const Eigen::VectorXd e = (log_q.array() - log_q.maxCoeff()).exp();
    q.row(t) = (e / e.sum()).transpose();
    // For terms that read state_transition.
    if (posterior->state_transition.size() > 0) set_independent_of_previous(posterior, t);
  }
}

std::string to_string(StatePosterior family) { return family == StatePosterior::kChain ? "chain" : "filtered"; }

StatePosterior parse_state_posterior(const std::string& text) {
  if (text == "chain") return StatePosterior::kChain;
  if (text == "filtered") return StatePosterior::kFiltered;
  throw InputError("--state-posterior: expected chain or filtered, got '" + text + "'");
}

void prepare_state_transition(VariationalParams* posterior) {
  const long s = posterior->state_prob.cols();
  if (posterior->state_transition.rows() == posterior->num_frames() && posterior->state_transition.cols() == s * s) return;
  posterior->state_transition.resize(posterior->num_frames(), s * s);
  for (int t = 0; t < posterior->num_frames(); ++t) set_independent_of_previous(posterior, t);
}

void update_state_chain(const GenerativeParams& params, const RowMatrix& z, VariationalParams* posterior, int first,
                        int end) {
  const int s = params.config.num_states;
  const int t_end = end < 0 ? posterior->num_frames() : end;
  prepare_state_transition(posterior);
  if (t_end <= first) return;
  // phi_t b_t per frame, each scaled to a maximum of 1 (the scale cancels in every ratio below).
  std::vector<Eigen::VectorXd> weighted(t_end - first);
  std::vector<Eigen::MatrixXd> switching(t_end - first);  // P_t, for t >= 1
  Eigen::VectorXd backward = Eigen::VectorXd::Ones(s);
  for (int t = t_end - 1; t >= first; --t) {
    const Eigen::VectorXd log_phi = log_latent_factor(params, z, *posterior, t);
    Eigen::VectorXd w = (log_phi.array() - log_phi.maxCoeff()).exp().matrix().cwiseProduct(backward);
    w /= w.maxCoeff();
    weighted[t - first] = w;
    if (t > 0) {
      switching[t - first] = switch_probabilities(params, z.row(t - 1).data());
      backward = switching[t - first] * w;
      backward /= backward.maxCoeff();
    }
  }
  RowMatrix& q = posterior->state_prob;
  for (int t = first; t < t_end; ++t) {
    const Eigen::VectorXd& w = weighted[t - first];
    if (t == 0) {
      const Eigen::VectorXd logits = Eigen::Map<const Eigen::VectorXd>(params.initial_state_logits.data(), s);
      const Eigen::VectorXd prior = (logits.array() - logits.maxCoeff()).exp();
      q.row(0) = normalized(prior.cwiseProduct(w).cwiseMax(1e-300)).transpose();
      continue;
    }
    const Eigen::MatrixXd& p = switching[t - first];
    Eigen::VectorXd marginal = Eigen::VectorXd::Zero(s);
    for (int from = 0; from < s; ++from) {
      const Eigen::VectorXd given = normalized(p.row(from).transpose().cwiseProduct(w).cwiseMax(1e-300));
      posterior->state_transition.row(t).segment(from * s, s) = given.transpose();
      marginal += q(t - 1, from) * given;
    }
    q.row(t) = normalized(marginal).transpose();
  }
}

void update_state_posteriors(StatePosterior family, const GenerativeParams& params, const RowMatrix& z,
                             VariationalParams* posterior, int first, int end) {
  if (family == StatePosterior::kChain) {
    update_state_chain(params, z, posterior, first, end);
  } else {
    update_state_posteriors(params, z, posterior, first, end);
  }
}

}  // namespace switchdyn
