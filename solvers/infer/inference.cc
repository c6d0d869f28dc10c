#include "solvers/infer/inference.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "datasets/csv.h"
#include "datasets/json_output.h"
#include "solvers/variational/elbo.h"
#include "solvers/infer/adaptive_forecast.h"
#include "solvers/infer/forecast_combination.h"
#include "solvers/evaluate/gap_filling.h"

namespace switchdyn {
namespace fs = std::filesystem;

Eigen::VectorXd filtered_log_densities(const Model& model, const RowMatrix& raw, const RowMatrix& normalised,
                                       const FilteredOptions& options, Prediction* prediction,
                                       RowMatrix* reconstruction_before) {
  Eigen::VectorXd density;
  Prediction predicted = predict_filtered(model, normalised, options, reconstruction_before, &density);
  for (long t = 0; t < density.size(); ++t) {
    if (!std::isnan(density(t))) density(t) -= model.normalization.observed_log_scale(raw, t);
  }
  if (prediction) *prediction = std::move(predicted);
  return density;
}

InferenceRun run_inference(const Model& model, const std::vector<Sequence>& sequences, PredictionProtocol protocol,
                           const InferOptions& options, Predictor predictor) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<RowMatrix> data = normalise_for_model(model, sequences);
  const std::vector<VariationalParams> posteriors = infer_posteriors(model, data, options);
  const int lag = model.config().max_lag();
  const Normalization& norm = model.normalization;
  InferenceRun run;
  run.protocol = protocol;
  run.predictor = predictor;
  run.error_autocorrelation = model.error_autocorrelation;
  for (size_t n = 0; n < sequences.size(); ++n) {
    SequenceInference out;
    out.name = sequences[n].name;
    out.columns = sequences[n].columns;
    out.posterior = posteriors[n];
    const Prediction recon = reconstruct(model.params, posteriors[n]);
    Prediction normalised_prediction;
    RowMatrix reconstruction_before = recon.mean;  // what residual-carry subtracts at row t-1
    if (protocol == PredictionProtocol::kSmoothed) {
      normalised_prediction = predict_one_step(model.params, posteriors[n]);
    } else {
      FilteredOptions filtered;
      filtered.infer.seed = options.seed;
      filtered.infer.num_threads = options.num_threads;
      out.log_density = filtered_log_densities(model, sequences[n].values, data[n], filtered, &normalised_prediction,
                                               &reconstruction_before);
    }
    out.elbo = evaluate_elbo(model.params, data[n], posteriors[n], posteriors[n].mean).elbo() -
               norm.observed_log_scale(sequences[n].values);
    const RowMatrix latent = norm.invert(normalised_prediction.mean);
    const RowMatrix carried_normalised = carry_residual(normalised_prediction.mean, reconstruction_before, data[n], lag);
    const RowMatrix carried = norm.invert(carried_normalised);
    // Residual-carry's error is the latent one plus the change of the emission residual, not
    // the latent error plus fresh observation noise: its own sd when the model has one.
    const bool carry = predictor != Predictor::kLatent;
    const RowMatrix carry_sd = carry && model.carry_sd.size() == normalised_prediction.sd.cols()
                                   ? carried_prediction_sd(normalised_prediction, model.carry_sd, lag)
                                   : normalised_prediction.sd;
    RowMatrix corrected_sd = carry_sd;
    const RowMatrix corrected = norm.invert(
        correct_prediction_errors(carried_normalised, data[n], model.error_autocorrelation, lag, &corrected_sd));
    const RowMatrix& truth = sequences[n].values;
    const RowMatrix persistence = persistence_forecast(truth), velocity = constant_velocity_forecast(truth);
    const RowMatrix corrected_sd_data = norm.invert_sd(corrected_sd);
    // Both forecast from frame 1, though scored from `lag`: frame 1's errors (the model's
    // against repeating frame 0) then weigh frame 2's combination. Without them the fitted
    // dynamics alone predict frame 2, which costs dearly where they fail (CMU 85_02 in room
    // coordinates: 2.14% against 1.95%, docs/results.md).
    const int first_forecast = std::min(lag, 1);
    const AdaptiveForecast adaptive_normalised = adaptive_forecast(model.params, data[n], first_forecast);
    const Prediction adaptive{norm.invert(adaptive_normalised.mean), norm.invert_sd(adaptive_normalised.sd), {}};
    // The fitted dynamics first: before any error is measured the combination is theirs.
    const CombinedForecast combined =
        combine_forecasts(truth, {&corrected, &adaptive.mean, &persistence, &velocity},
                          {&corrected_sd_data, &adaptive.sd, nullptr, nullptr}, first_forecast);
    out.combined_weights = combined.mean_weights();
    switch (predictor) {
      case Predictor::kLatent: out.prediction = {latent, norm.invert_sd(carry_sd), {}}; break;
      case Predictor::kResidualCarry: out.prediction = {carried, norm.invert_sd(carry_sd), {}}; break;
      case Predictor::kCorrected: out.prediction = {corrected, corrected_sd_data, {}}; break;
      case Predictor::kCombined: out.prediction = {combined.mean, combined.sd, {}}; break;
      case Predictor::kAdaptive: out.prediction = adaptive; break;
    }
    out.reconstruction = {norm.invert(recon.mean), norm.invert_sd(recon.sd), {}};
    out.prediction_error = error_sums(truth, out.prediction.mean, lag);
    out.latent_prediction_error = error_sums(truth, latent, lag);
    out.carry_prediction_error = error_sums(truth, carried, lag);
    out.corrected_prediction_error = error_sums(truth, corrected, lag);
    out.combined_prediction_error = error_sums(truth, combined.mean, lag);
    run.combined_prediction_error += out.combined_prediction_error;
    out.adaptive_prediction_error = error_sums(truth, adaptive.mean, lag);
    run.adaptive_prediction_error += out.adaptive_prediction_error;
    run.latent_prediction_error += out.latent_prediction_error;
    run.carry_prediction_error += out.carry_prediction_error;
    run.corrected_prediction_error += out.corrected_prediction_error;
    out.reconstruction_error = error_sums(truth, out.reconstruction.mean, 0);
    out.persistence_error = error_sums(truth, persistence, lag);
    out.velocity_error = error_sums(truth, velocity, lag);
    out.prediction_calibration = calibration_sums(truth, out.prediction.mean, out.prediction.sd, lag);
    run.prediction_calibration += out.prediction_calibration;
    run.prediction_error += out.prediction_error;
    run.reconstruction_error += out.reconstruction_error;
    run.persistence_error += out.persistence_error;
    run.velocity_error += out.velocity_error;
    run.sequences.push_back(std::move(out));
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

void score_imputation(const std::vector<Sequence>& originals, const std::vector<HiddenMask>& masks, InferenceRun* run) {
  run->scored_imputation = true;
  for (size_t n = 0; n < run->sequences.size(); ++n) {
    SequenceInference& s = run->sequences[n];
    const RowMatrix truth = masks[n].select(originals[n].values, RowMatrix::Constant(originals[n].values.rows(),
                                                                                      originals[n].values.cols(), std::nan("")));
    s.imputation_error = error_sums(truth, s.reconstruction.mean, 0);
    const RowMatrix seen = masks[n].select(RowMatrix::Constant(truth.rows(), truth.cols(), std::nan("")), originals[n].values);
    s.corrected_imputation_error = error_sums(truth, fill_with_residual_interpolation(seen, s.reconstruction.mean), 0);
    run->imputation_error += s.imputation_error;
    s.spline_imputation_error = error_sums(truth, fill_with_residual_spline(seen, s.reconstruction.mean), 0);
    run->corrected_imputation_error += s.corrected_imputation_error;
    run->spline_imputation_error += s.spline_imputation_error;
  }
}

namespace {

// Per frame, pooled over sequences: the ELBO, and the predictive log density over the frames
// that have one (NaN when none has).
struct LikelihoodPerFrame {
  double elbo_sum = 0.0, density_sum = 0.0;
  long frames = 0, predicted = 0;

  void add(const SequenceInference& s) {
    elbo_sum += s.elbo;
    frames += s.posterior.num_frames();
    for (long t = 0; t < s.log_density.size(); ++t) {
      if (std::isnan(s.log_density(t))) continue;
      density_sum += s.log_density(t);
      ++predicted;
    }
  }
  double elbo() const { return frames ? elbo_sum / static_cast<double>(frames) : std::nan(""); }
  double log_density() const { return predicted ? density_sum / static_cast<double>(predicted) : std::nan(""); }
};

void write_states(const SequenceInference& s, const std::string& path) {
  const RowMatrix& q = s.posterior.state_prob;
  std::vector<std::string> header{"frame", "state"};
  for (long k = 0; k < q.cols(); ++k) header.push_back("p_state" + std::to_string(k));
  RowMatrix table(q.rows(), q.cols() + 2);
  const std::vector<int> states = most_likely_states(q);
  for (long t = 0; t < q.rows(); ++t) {
    table(t, 0) = static_cast<double>(t);
    table(t, 1) = states[t];
    table.row(t).tail(q.cols()) = q.row(t);
  }
  write_csv(path, header, table);
}

void write_latents(const SequenceInference& s, const std::string& path) {
  const long k = s.posterior.mean.cols();
  std::vector<std::string> header{"frame"};
  for (long i = 0; i < k; ++i) header.push_back("z" + std::to_string(i) + "_mean");
  for (long i = 0; i < k; ++i) header.push_back("z" + std::to_string(i) + "_sd");
  RowMatrix table(s.posterior.mean.rows(), 2 * k + 1);
  for (long t = 0; t < table.rows(); ++t) table(t, 0) = static_cast<double>(t);
  table.middleCols(1, k) = s.posterior.mean;
  table.rightCols(k) = s.posterior.log_sd.array().exp().matrix();
  write_csv(path, header, table);
}

void write_log_density(const SequenceInference& s, const std::string& path) {
  RowMatrix table(s.log_density.size(), 2);
  for (long t = 0; t < table.rows(); ++t) table(t, 0) = static_cast<double>(t);
  table.col(1) = s.log_density;
  write_csv(path, {"frame", "log_density"}, table);
}

void add_likelihood(const LikelihoodPerFrame& l, PredictionProtocol protocol, Json* out) {
  (*out)["elbo_per_frame"] = l.elbo();
  if (protocol == PredictionProtocol::kFiltered) (*out)["predictive_log_density_per_frame"] = l.log_density();
}

// The one-step NRMSE of the chosen predictor and of each one, under the same keys overall
// (InferenceRun) and per sequence (SequenceInference).
template <typename Scores>
void add_prediction_nrmse(const Scores& s, Json* out) {
  (*out)["prediction_nrmse"] = s.prediction_error.nrmse_percent();
  (*out)["latent_prediction_nrmse"] = s.latent_prediction_error.nrmse_percent();
  (*out)["residual_carry_prediction_nrmse"] = s.carry_prediction_error.nrmse_percent();
  (*out)["corrected_prediction_nrmse"] = s.corrected_prediction_error.nrmse_percent();
  (*out)["combined_prediction_nrmse"] = s.combined_prediction_error.nrmse_percent();
  (*out)["adaptive_prediction_nrmse"] = s.adaptive_prediction_error.nrmse_percent();
}

LikelihoodPerFrame pooled_likelihood(const InferenceRun& run) {
  LikelihoodPerFrame pooled;
  for (const SequenceInference& s : run.sequences) pooled.add(s);
  return pooled;
}

}  // namespace

double elbo_per_frame(const InferenceRun& run) { return pooled_likelihood(run).elbo(); }
double predictive_log_density_per_frame(const InferenceRun& run) { return pooled_likelihood(run).log_density(); }

std::string metrics_json(const InferenceRun& run) {
  Json json;
  json["protocol"] = to_string(run.protocol);
  json["predictor"] = to_string(run.predictor);
  json["error_autocorrelation"] = run.error_autocorrelation;
  json["error_autocorrelation_definition"] =
      "rho of the corrected predictor: lag-1 regression of residual-carry's one-step errors on the training fit";
  json["combined_definition"] =
      "the corrected, adaptive, persistence and constant-velocity forecasts averaged with weights inversely proportional to the "
      "square of each one's discounted (0.9 per frame) mean squared error over the frames before (from frame 1, where "
      "all but the corrected one repeat frame 0), the corrected one alone before any; combined_weights = each one's "
      "mean weight over the sequence's predicted frames";
  json["adaptive_definition"] =
      "two forecasts of the next increment averaged by their discounted (0.95 per frame) predictive likelihood: "
      "x^_t = x_{t-1} + W dm^_t + dr^_t, the increments of the frames' projections onto the emission (dm) and of what "
      "it leaves (dr, pooled over channels) each regressed on their two previous increments over the frames before t, "
      "discounted 0.95 per frame, ridge 0.05; and x^_t = x_{t-1} + a1 dx_{t-1} + a2 dx_{t-2}, one AR(2) of every "
      "channel's increments with a prior of 10 frames at no change (adaptive_forecast.h)";
  json["nrmse_definition"] =
      "100*sqrt(mean((x-xhat)^2))/sqrt(mean(x^2)) over observed entries, data units; prediction, persistence (x^_t = "
      "x_{t-1}) and constant velocity (x^_t = 2 x_{t-1} - x_{t-2}) over frames >= max lag";
  json["calibration_definition"] =
      "of the predictor's sd over the same entries: coverage_95 = share with |x-xhat| <= 1.96 sd (0.95 when calibrated), "
      "z_rms = sqrt(mean(((x-xhat)/sd)^2)) (1 when calibrated)";
  json["likelihood_definition"] =
      "in the data's units, the model fixed: elbo_per_frame = ELBO of the inferred posterior over frames; "
      "predictive_log_density_per_frame (filtered protocol) = mean of log p(x_t | x_{<t}) over frames >= max lag, each "
      "frame's in NAME/log_density.csv";
  Json overall = Json::object();
  add_prediction_nrmse(run, &overall);
  overall["reconstruction_nrmse"] = run.reconstruction_error.nrmse_percent();
  overall["persistence_nrmse"] = run.persistence_error.nrmse_percent();
  overall["constant_velocity_nrmse"] = run.velocity_error.nrmse_percent();
  overall["prediction_rmse"] = run.prediction_error.rmse();
  overall["prediction_coverage_95"] = run.prediction_calibration.coverage_95();
  overall["prediction_z_rms"] = run.prediction_calibration.z_rms();
  add_likelihood(pooled_likelihood(run), run.protocol, &overall);
  if (run.scored_imputation) {
    overall["imputation_rmse"] = run.imputation_error.rmse();
    overall["imputation_nrmse"] = run.imputation_error.nrmse_percent();
    overall["imputation_rmse_residual_interpolated"] = run.corrected_imputation_error.rmse();
    overall["imputation_rmse_residual_spline"] = run.spline_imputation_error.rmse();
    overall["hidden_entries"] = run.imputation_error.count;
  }
  json["overall"] = overall;
  Json sequences = Json::object();
  for (const SequenceInference& s : run.sequences) {
    Json one = {{"frames", s.posterior.num_frames()}};
    add_prediction_nrmse(s, &one);
    one.update(Json{{"combined_weights",
                     {{"corrected", s.combined_weights(0)},
                      {"adaptive", s.combined_weights(1)},
                      {"persistence", s.combined_weights(2)},
                      {"constant_velocity", s.combined_weights(3)}}},
                    {"reconstruction_nrmse", s.reconstruction_error.nrmse_percent()},
                    {"persistence_nrmse", s.persistence_error.nrmse_percent()},
                    {"constant_velocity_nrmse", s.velocity_error.nrmse_percent()},
                    {"prediction_coverage_95", s.prediction_calibration.coverage_95()},
                    {"prediction_z_rms", s.prediction_calibration.z_rms()}});
    LikelihoodPerFrame likelihood;
    likelihood.add(s);
    add_likelihood(likelihood, run.protocol, &one);
    if (run.scored_imputation) one["imputation_rmse"] = s.imputation_error.rmse();
    sequences[s.name] = one;
  }
  json["sequences"] = sequences;
  json["seconds"] = run.seconds;
  return json_text(json);
}

void write_fit_history(const FitReport& report, const std::string& path) {
  RowMatrix table(static_cast<long>(report.history.size()), 8);
  for (size_t i = 0; i < report.history.size(); ++i) {
    const RoundRecord& r = report.history[i];
    table.row(static_cast<long>(i)) << r.round, r.seconds, r.terms.elbo(), r.terms.reconstruction, r.terms.categorical_kl,
        r.terms.gaussian_kl, r.obs_sd, r.terms.elbo_per_entry();
  }
  write_csv(path, {"round", "seconds", "elbo", "reconstruction", "categorical_kl", "gaussian_kl", "obs_sd", "elbo_per_entry"},
            table);
}

void write_inference_outputs(const InferenceRun& run, const std::string& dir) {
  fs::create_directories(dir);
  for (const SequenceInference& s : run.sequences) {
    const std::string folder = (fs::path(dir) / s.name).string();
    fs::create_directories(folder);
    write_csv(folder + "/prediction.csv", s.columns, s.prediction.mean);
    write_csv(folder + "/prediction_sd.csv", s.columns, s.prediction.sd);
    write_csv(folder + "/reconstruction.csv", s.columns, s.reconstruction.mean);
    write_states(s, folder + "/states.csv");
    write_latents(s, folder + "/latents.csv");
    if (s.log_density.size() > 0) write_log_density(s, folder + "/log_density.csv");
  }
  write_file_atomically((fs::path(dir) / "metrics.json").string(), metrics_json(run));
}

}  // namespace switchdyn
