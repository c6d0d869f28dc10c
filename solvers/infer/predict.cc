#include "solvers/infer/predict.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ceres_model/transition.h"
#include "datasets/errors.h"
#include "solvers/train/initialize.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {

std::string to_string(PredictionProtocol protocol) {
  return protocol == PredictionProtocol::kFiltered ? "filtered" : "smoothed";
}

PredictionProtocol parse_prediction_protocol(const std::string& text) {
  if (text == "smoothed") return PredictionProtocol::kSmoothed;
  if (text == "filtered") return PredictionProtocol::kFiltered;
  throw InputError("--protocol: expected smoothed or filtered, got '" + text + "'");
}

std::string to_string(Predictor predictor) {
  switch (predictor) {
    case Predictor::kLatent: return "latent";
    case Predictor::kCorrected: return "corrected";
    case Predictor::kCombined: return "combined";
    case Predictor::kAdaptive: return "adaptive";
    case Predictor::kResidualCarry: break;
  }
  return "residual-carry";
}

Predictor parse_predictor(const std::string& text) {
  if (text == "latent") return Predictor::kLatent;
  if (text == "residual-carry") return Predictor::kResidualCarry;
  if (text == "corrected") return Predictor::kCorrected;
  if (text == "combined") return Predictor::kCombined;
  if (text == "adaptive") return Predictor::kAdaptive;
  throw InputError("--predictor: expected corrected, combined, adaptive, residual-carry or latent, got '" + text + "'");
}

RowMatrix carry_residual(const RowMatrix& latent, const RowMatrix& reconstruction, const RowMatrix& data, int first_row) {
  RowMatrix out = latent;
  Eigen::RowVectorXd residual = Eigen::RowVectorXd::Zero(data.cols());
  for (long t = 0; t < data.rows(); ++t) {
    if (t >= first_row) out.row(t) += residual;
    for (long c = 0; c < data.cols(); ++c) {
      if (!std::isnan(data(t, c))) residual(c) = data(t, c) - reconstruction(t, c);
    }
  }
  return out;
}

Prediction reconstruct(const GenerativeParams& params, const VariationalParams& q) {
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  Prediction out;
  out.mean = (q.mean * w.transpose()).rowwise() + b.transpose();
  const RowMatrix variance = (2.0 * q.log_sd.array()).exp().matrix() * w.array().square().matrix().transpose();
  out.sd = (variance.array() + params.obs_sd * params.obs_sd).sqrt().matrix();
  return out;
}

Eigen::VectorXd predictive_state_weights(const GenerativeParams& params, const VariationalParams& q, int t) {
  if (t == 0) {
    const Eigen::VectorXd logits = Eigen::Map<const Eigen::VectorXd>(params.initial_state_logits.data(), params.config.num_states);
    const Eigen::VectorXd e = (logits.array() - logits.maxCoeff()).exp();
    return e / e.sum();
  }
  return (q.state_prob.row(t - 1) * switch_probabilities(params, q.mean.row(t - 1).data())).transpose();
}

namespace {

// Mean and sd of the predictive mixture for frame t, from posterior means of frames < t.
void predict_frame(const GenerativeParams& params, const VariationalParams& q, int t, const Eigen::MatrixXd& w,
                   const Eigen::VectorXd& b, Prediction* out) {
  const ModelConfig& c = params.config;
  const int k = c.latent_dim, d = params.num_channels;
  std::vector<const double*> lagged;
  for (int lag : c.lags) lagged.push_back(q.mean.row(t - lag).data());
  const Eigen::VectorXd weights = predictive_state_weights(params, q, t);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d), second = Eigen::VectorXd::Zero(d);
  Eigen::VectorXd mu(k), log_sd(k);
  const Eigen::MatrixXd w_sq = w.array().square().matrix();
  for (int s = 0; s < c.num_states; ++s) {
    transition_moments(params.layout(), params.transition[s].data(), lagged.data(), mu.data(), log_sd.data());
    const Eigen::VectorXd x = w * mu + b;
    const Eigen::VectorXd var = w_sq * (2.0 * log_sd.array()).exp().matrix();
    mean += weights(s) * x;
    second += weights(s) * (x.cwiseAbs2() + var);
  }
  const double obs_var = params.obs_sd * params.obs_sd;
  for (int i = 0; i < d; ++i) {
    const double latent_var = std::max(second(i) - mean(i) * mean(i), 0.0);
    out->mean(t, i) = mean(i);
    out->latent_variance(t, i) = latent_var;
    out->sd(t, i) = std::sqrt(latent_var + obs_var);
  }
}

}  // namespace

double predictive_log_density(const GenerativeParams& params, const VariationalParams& q, int t, const double* x) {
  const ModelConfig& c = params.config;
  const int k = c.latent_dim, d = params.num_channels;
  const Eigen::MatrixXd w_all = params.emission_matrix();
  const Eigen::VectorXd b_all = params.emission_bias();
  std::vector<int> observed;
  for (int i = 0; i < d; ++i) {
    if (!std::isnan(x[i])) observed.push_back(i);
  }
  const int n = static_cast<int>(observed.size());
  if (n == 0) return 0.0;
  Eigen::MatrixXd w(n, k);
  Eigen::VectorXd r0(n);
  for (int j = 0; j < n; ++j) {
    w.row(j) = w_all.row(observed[j]);
    r0(j) = x[observed[j]] - b_all(observed[j]);
  }
  const double obs_var = params.obs_sd * params.obs_sd;
  const Eigen::MatrixXd wtw = w.transpose() * w;
  std::vector<const double*> lagged;
  for (int lag : c.lags) lagged.push_back(q.mean.row(t - lag).data());
  const Eigen::VectorXd weights = predictive_state_weights(params, q, t);
  Eigen::VectorXd mu(k), log_sd(k);
  std::vector<double> terms;
  for (int s = 0; s < c.num_states; ++s) {
    if (!(weights(s) > 0.0)) continue;
    transition_moments(params.layout(), params.transition[s].data(), lagged.data(), mu.data(), log_sd.data());
    // Cov = obs_var I + W D W^T, D = diag(sd^2). Woodbury with M = D^-1 + W^T W / obs_var:
    //   Cov^-1 = I / obs_var - W M^-1 W^T / obs_var^2,  log det Cov = n log obs_var + log det D + log det M.
    const Eigen::VectorXd r = r0 - w * mu;
    const Eigen::VectorXd inv_d = (-2.0 * log_sd.array()).exp().matrix();
    Eigen::MatrixXd m = wtw / obs_var;
    m.diagonal() += inv_d;
    const Eigen::LLT<Eigen::MatrixXd> llt(m);
    const Eigen::VectorXd wr = w.transpose() * r;
    const double quad = r.squaredNorm() / obs_var - wr.dot(llt.solve(wr)) / (obs_var * obs_var);
    const Eigen::MatrixXd l = llt.matrixL();
    const double log_det = n * std::log(obs_var) + 2.0 * log_sd.sum() + 2.0 * l.diagonal().array().log().sum();
    terms.push_back(std::log(weights(s)) - 0.5 * (quad + log_det + n * std::log(2.0 * std::acos(-1.0))));
  }
  if (terms.empty()) return -std::numeric_limits<double>::infinity();
  const double top = *std::max_element(terms.begin(), terms.end());
  double sum = 0.0;
  for (double v : terms) sum += std::exp(v - top);
  return top + std::log(sum);
}

Prediction predict_one_step(const GenerativeParams& params, const VariationalParams& q) {
  Prediction out = reconstruct(params, q);
  out.latent_variance = RowMatrix::Zero(out.mean.rows(), out.mean.cols());
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  for (int t = params.config.max_lag(); t < q.num_frames(); ++t) predict_frame(params, q, t, w, b, &out);
  return out;
}

Eigen::VectorXd carried_residual_sd(const GenerativeParams& params, const std::vector<const RowMatrix*>& data,
                                    const std::vector<VariationalParams>& posteriors) {
  const int d = params.num_channels;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(d);
  for (size_t n = 0; n < data.size(); ++n) {
    const RowMatrix& x = *data[n];
    const RowMatrix recon = reconstruct(params, posteriors[n]).mean;
    Eigen::VectorXd last = Eigen::VectorXd::Constant(d, std::nan(""));
    for (long t = 0; t < x.rows(); ++t) {
      for (int c = 0; c < d; ++c) {
        if (std::isnan(x(t, c))) continue;
        const double residual = x(t, c) - recon(t, c);
        if (!std::isnan(last(c))) {
          sum(c) += (residual - last(c)) * (residual - last(c));
          ++count(c);
        }
        last(c) = residual;
      }
    }
  }
  Eigen::VectorXd sd(d);
  for (int c = 0; c < d; ++c) sd(c) = count(c) > 0 ? std::sqrt(sum(c) / count(c)) : params.obs_sd;
  return sd;
}

RowMatrix carried_prediction_sd(const Prediction& prediction, const Eigen::VectorXd& carry_sd, int first_row) {
  RowMatrix sd = prediction.sd;
  for (long t = first_row; t < sd.rows(); ++t) {
    sd.row(t) = (prediction.latent_variance.row(t).array() + carry_sd.transpose().array().square()).sqrt();
  }
  return sd;
}

double carried_error_autocorrelation(const GenerativeParams& params, const std::vector<const RowMatrix*>& data,
                                     const std::vector<VariationalParams>& posteriors) {
  const int lag = params.config.max_lag();
  double cross = 0.0, previous_sq = 0.0;
  for (size_t n = 0; n < data.size(); ++n) {
    const RowMatrix& x = *data[n];
    const RowMatrix recon = reconstruct(params, posteriors[n]).mean;
    const RowMatrix carried = carry_residual(predict_one_step(params, posteriors[n]).mean, recon, x, lag);
    for (long t = lag + 1; t < x.rows(); ++t) {
      for (long c = 0; c < x.cols(); ++c) {
        const double e = x(t, c) - carried(t, c), before = x(t - 1, c) - carried(t - 1, c);
        if (std::isnan(e) || std::isnan(before)) continue;
        cross += e * before;
        previous_sq += before * before;
      }
    }
  }
  if (!(previous_sq > 0.0)) return 0.0;
  return std::clamp(cross / previous_sq, -kMaxErrorAutocorrelation, kMaxErrorAutocorrelation);
}

RowMatrix correct_prediction_errors(const RowMatrix& prediction, const RowMatrix& data, double rho, int first_row,
                                    RowMatrix* sd) {
  RowMatrix out = prediction;
  for (long c = 0; c < data.cols(); ++c) {
    long last = -1;  // the channel's last row with an error
    double error = 0.0;
    for (long t = std::max(first_row, 0); t < data.rows(); ++t) {
      if (last >= 0) {
        const double decay = std::pow(rho, static_cast<double>(t - last));
        out(t, c) += decay * error;
        if (sd) (*sd)(t, c) *= std::sqrt(std::max(1.0 - decay * decay, 0.0));
      }
      if (!std::isnan(data(t, c)) && !std::isnan(prediction(t, c))) {
        error = data(t, c) - prediction(t, c);
        last = t;
      }
    }
  }
  return out;
}

InferOptions FilteredOptions::quick_infer_options() {
  InferOptions o;
  o.max_rounds = 8;
  o.min_rounds = 3;
  o.convergence_window = 2;
  o.iterations_per_round = 3;
  return o;
}

Prediction predict_filtered(const Model& model, const RowMatrix& x, const FilteredOptions& options,
                            RowMatrix* filtered_reconstruction, Eigen::VectorXd* log_density) {
  const GenerativeParams& params = model.params;
  const int lag = params.config.max_lag();
  const int window = options.window > 0 ? options.window : 2 * lag + 8;
  const int frames = static_cast<int>(x.rows());
  // Warm starts: every frame begins at its projection onto the emission.
  VariationalParams q = initial_model_posterior(model, x, /*causal=*/true);
  refine_posterior_range(model, x, 0, lag, options.infer, &q);
  Prediction out = reconstruct(params, q);
  out.latent_variance = RowMatrix::Zero(out.mean.rows(), out.mean.cols());
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  if (filtered_reconstruction) *filtered_reconstruction = out.mean;
  if (log_density) log_density->setConstant(frames, std::nan(""));
  for (int t = lag; t < frames; ++t) {
    if (t > lag) refine_posterior_range(model, x, std::max(0, t - window), t, options.infer, &q);
    predict_frame(params, q, t, w, b, &out);
    if (log_density) (*log_density)(t) = predictive_log_density(params, q, t, x.row(t).data());
    if (filtered_reconstruction) filtered_reconstruction->row(t - 1) = q.mean.row(t - 1) * w.transpose() + b.transpose();
  }
  return out;
}

}  // namespace switchdyn
