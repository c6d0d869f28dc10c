#pragma once
// Inference on new data with a fitted model, its predictions in the data's own units, the
// scores beside the persistence baseline, and the files `switchdyn infer` writes.

#include <string>
#include <vector>

#include "datasets/hide.h"
#include "datasets/sequence.h"
#include "solvers/train/fit.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/infer/predict.h"

namespace switchdyn {

struct SequenceInference {
  std::string name;
  std::vector<std::string> columns;
  Prediction prediction;      // one-step-ahead, original units (rows < max lag: reconstruction)
  Prediction reconstruction;  // W m_t + b, original units
  VariationalParams posterior;
  ErrorSums prediction_error;      // rows >= max lag, of the chosen predictor
  ErrorSums latent_prediction_error;  // the paper's x^ = W z^ + b, same rows
  ErrorSums carry_prediction_error;   // residual-carry, same rows
  ErrorSums corrected_prediction_error;  // corrected (residual-carry + rho e_{t-1}), same rows
  ErrorSums combined_prediction_error;   // corrected, adaptive, persistence and constant velocity combined, same rows
  ErrorSums adaptive_prediction_error;   // dynamics learnt on the sequence itself (adaptive_forecast.h), same rows
  // Mean weight of corrected, adaptive, persistence and constant velocity in the combined predictor.
  Eigen::Vector4d combined_weights = Eigen::Vector4d::Zero();
  ErrorSums reconstruction_error;  // all rows
  ErrorSums persistence_error;     // x^_t = x_{t-1}, same rows as prediction_error
  ErrorSums velocity_error;        // x^_t = 2 x_{t-1} - x_{t-2} (constant_velocity_forecast), same rows
  CalibrationSums prediction_calibration;  // of the chosen predictor's sd, same rows
  ErrorSums imputation_error;      // reconstruction on entries hidden by --hide (score_imputation)
  ErrorSums corrected_imputation_error;  // the same, corrected by interpolated residuals
  ErrorSums spline_imputation_error;     // corrected by residuals interpolated by a spline (impute's default)
  // In the data's units (densities of x, not of the normalised x), with the model fixed: the
  // ELBO of the inferred posterior, and under the filtered protocol (else empty) each frame's
  // one-step predictive log density log p(x_t | x_{<t}) (filtered_log_densities).
  double elbo = 0.0;
  Eigen::VectorXd log_density;
};

struct InferenceRun {
  PredictionProtocol protocol = PredictionProtocol::kSmoothed;
  Predictor predictor = Predictor::kCombined;
  double error_autocorrelation = 0.0;  // the model's rho, what kCorrected applied
  std::vector<SequenceInference> sequences;
  ErrorSums prediction_error, latent_prediction_error, carry_prediction_error, corrected_prediction_error,
      combined_prediction_error, adaptive_prediction_error, reconstruction_error,
      persistence_error,
      velocity_error, imputation_error, corrected_imputation_error,
      spline_imputation_error;
  CalibrationSums prediction_calibration;
  bool scored_imputation = false;
  double seconds = 0.0;
};

// log p(x_t | x_{<t}) of each row of `raw` in its units: predictive_log_density under the
// filtered protocol (predict_filtered) on its normalised copy, less the log scales of the row's
// observed entries; NaN in rows < max lag. `prediction` and `reconstruction_before` (when not
// null) receive what predict_filtered returns for them.
Eigen::VectorXd filtered_log_densities(const Model& model, const RowMatrix& raw, const RowMatrix& normalised,
                                       const FilteredOptions& options, Prediction* prediction = nullptr,
                                       RowMatrix* reconstruction_before = nullptr);

InferenceRun run_inference(const Model& model, const std::vector<Sequence>& sequences, PredictionProtocol protocol,
                           const InferOptions& options, Predictor predictor = Predictor::kCombined);

// Scores the reconstruction on the entries that were hidden (masks[n] true) against the
// values before hiding, alone and corrected by interpolated residuals (gap_filling.h).
void score_imputation(const std::vector<Sequence>& originals, const std::vector<HiddenMask>& masks, InferenceRun* run);

// DIR/NAME/{prediction,prediction_sd,reconstruction,states,latents}.csv (and log_density.csv
// under the filtered protocol) and DIR/metrics.json.
void write_inference_outputs(const InferenceRun& run, const std::string& dir);
std::string metrics_json(const InferenceRun& run);
// Per frame, pooled over the run's sequences (NaN where none): the ELBO and, under the filtered
// protocol, the one-step predictive log density (the frames that have one).
double elbo_per_frame(const InferenceRun& run);
double predictive_log_density_per_frame(const InferenceRun& run);

// The ELBO and its terms per round of a fit, as CSV:
// round,seconds,elbo,reconstruction,categorical_kl,gaussian_kl,obs_sd,elbo_per_entry
void write_fit_history(const FitReport& report, const std::string& path);

}  // namespace switchdyn
