#pragma once
// One-step-ahead prediction (paper §5): x^_t = W z^_t + b with
//   z^_t = sum_s p(s_t = s | s_{t-1}, z_{t-1}) mu_s(z_{t-lags}),
// and the sd of the predictive mixture of N(W mu_s + b, W diag(sd_s^2) W^T + obs_sd^2 I).
// Two protocols:
//  - smoothed: the past latents come from inference on the whole sequence (the authors' code);
//  - filtered: frame t is predicted from inference on frames < t only (a true online roll:
//    a fixed window of recent frames is refined at each step, warm-started, older frames held).
// All in normalised units; the model's Normalization converts back.

#include <string>

#include "solvers/train/fit.h"

namespace switchdyn {

enum class PredictionProtocol { kSmoothed, kFiltered };

// How the predicted latent becomes a predicted frame.
enum class Predictor {
  // x^_t = W z^_t + b + (x_{t-1} - (W m_{t-1} + b)): the model's predicted change added to the
  // last frame. What the linear emission cannot represent (poses unlike the training data)
  // carries over from the last observed value of each channel instead of being lost.
  kResidualCarry,
  kLatent,  // paper §5: x^_t = W z^_t + b
  // kResidualCarry plus the part of its error that the last error predicts: residual-carry's
  // one-step errors are autocorrelated where the model misses a smooth part of the motion, on
  // the training fit and on held-out data alike, so x^_t = carry_t + rho e_{t-1}, rho that of
  // the training fit (Model::error_autocorrelation). (Measurements: docs/design_measurements.md.)
  kCorrected,
  // The default: kCorrected, kAdaptive, persistence and constant velocity combined online, each
  // frame weighted by the inverse square of each one's discounted error over the frames before
  // it (forecast_combination.h). On data like the training data the fitted dynamics predict
  // best and take the weight; on a recording unlike it, where they do not carry over, the
  // dynamics learnt online (or, where the motion is a random walk frame to frame, persistence).
  kCombined,
  // Dynamics learnt on the sequence itself as it is predicted, in the model's latent
  // coordinates (adaptive_forecast.h): for recordings unlike the training data.
  kAdaptive,
};
std::string to_string(Predictor predictor);
Predictor parse_predictor(const std::string& text);
std::string to_string(PredictionProtocol protocol);
PredictionProtocol parse_prediction_protocol(const std::string& text);

struct Prediction {
  RowMatrix mean;  // T x D
  RowMatrix sd;    // T x D
  // T x D, one-step predictions only: the latent part of the predictive variance (the
  // mixture's W diag(sd_s^2) W^T and the spread of its state means), without observation
  // noise; 0 in rows < max lag. What residual-carry's sd is built from.
  RowMatrix latent_variance;
};

// Posterior-mean reconstruction W m_t + b and its sd sqrt(W v_t W^T + obs_sd^2) per channel.
Prediction reconstruct(const GenerativeParams& params, const VariationalParams& posterior);

// Mixture weights p(s_t | q(s_{t-1}), m_{t-1}) used by the predictions.
Eigen::VectorXd predictive_state_weights(const GenerativeParams& params, const VariationalParams& posterior, int t);

// Row t >= max(lags): prediction of frame t from the posterior of frames < t; rows before hold
// the reconstruction.
Prediction predict_one_step(const GenerativeParams& params, const VariationalParams& posterior);

struct FilteredOptions {
  int window = 0;  // frames refined at each step; 0 = 2 * max(lags) + 8
  InferOptions infer = quick_infer_options();
  static InferOptions quick_infer_options();
};

// log p(x_t | x_{<t}) of frame t's observed entries (normalised units) under the predictive
// mixture sum_s w_s N(W mu_s + b, W diag(sd_s^2) W^T + obs_sd^2 I), w_s and mu_s, sd_s from the
// posterior means of frames < t (the same moments as predict_one_step, but the full mixture
// with the channels' shared latent covariance, not a per-channel moment match). Uncertainty
// of the lagged latents themselves is not propagated. NaN entries are marginalised out;
// 0 when none is observed.
double predictive_log_density(const GenerativeParams& params, const VariationalParams& posterior, int t, const double* x);

// Filtered protocol; filtered_reconstruction (when not null) receives row t-1's reconstruction
// from the inference of step t (frames < t), what kResidualCarry needs; log_density (when not
// null) predictive_log_density of every row t >= max(lags) under that inference (NaN before).
Prediction predict_filtered(const Model& model, const RowMatrix& normalised, const FilteredOptions& options,
                            RowMatrix* filtered_reconstruction = nullptr, Eigen::VectorXd* log_density = nullptr);

// Per-channel sd of the change of the emission residual r_t = x_t - (W m_t + b) since the
// channel's last observed frame: the error that residual-carry adds to the predicted latent
// change, measured on a fit's own posteriors (normalised units). A channel never observed twice
// gets the observation sd.
Eigen::VectorXd carried_residual_sd(const GenerativeParams& params, const std::vector<const RowMatrix*>& data,
                                    const std::vector<VariationalParams>& posteriors);

// Residual-carry's predictive sd, sqrt(latent_variance + carry_sd^2) per channel in rows >=
// first_row (the other rows keep prediction.sd).
RowMatrix carried_prediction_sd(const Prediction& prediction, const Eigen::VectorXd& carry_sd, int first_row);

// Pooled lag-1 regression coefficient of residual-carry's one-step errors (smoothed protocol,
// rows >= max lag) on the error of the frame before, over every channel of the training
// posteriors: sum e_t e_{t-1} / sum e_{t-1}^2 where both are observed, clipped to
// [-kMaxErrorAutocorrelation, kMaxErrorAutocorrelation]; 0 when no two consecutive errors exist.
constexpr double kMaxErrorAutocorrelation = 0.95;
double carried_error_autocorrelation(const GenerativeParams& params, const std::vector<const RowMatrix*>& data,
                                     const std::vector<VariationalParams>& posteriors);

// kCorrected from a kResidualCarry prediction: adds to row t > first_row rho^(t-a) e_a per
// channel, e_a = data - prediction at the channel's last frame a in [first_row, t) where it is
// observed (the AR(1) forecast of the error across a gap). When `sd` is given, its corrected
// rows are scaled by sqrt(1 - rho^(2 (t-a))): the error left once the AR(1) part is predicted.
RowMatrix correct_prediction_errors(const RowMatrix& prediction, const RowMatrix& data, double rho, int first_row,
                                    RowMatrix* sd = nullptr);

// kResidualCarry from a kLatent prediction: adds to row t >= first_row the last residual
// data - reconstruction observed before t, channel by channel (0 before any).
RowMatrix carry_residual(const RowMatrix& latent_prediction, const RowMatrix& reconstruction, const RowMatrix& data,
                         int first_row);

}  // namespace switchdyn
