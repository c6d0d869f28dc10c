#include "solvers/infer/apply_model.h"

#include <string>

#include "datasets/errors.h"

#include "solvers/evaluate/metrics.h"
#include "solvers/infer/predict.h"
#include "solvers/model/value_range.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {

GeneratedFrames generate_from(const Model& model, const VariationalParams& q, const GenerateOptions& options) {
  const int lag = model.config().max_lag();
  const RowMatrix context = q.mean.topRows(lag);
  const Eigen::VectorXd last_state = q.state_prob.row(lag - 1).transpose();
  GeneratedPaths paths = roll_dynamics(model.params, context, last_state, options);
  GeneratedFrames out;
  out.frames = model.normalization.invert(latents_to_frames(model.params, paths.mean_latents));
  out.states = std::move(paths.mean_states);
  for (const RowMatrix& latents : paths.sample_latents) {
    out.samples.push_back(model.normalization.invert(latents_to_frames(model.params, latents)));
  }
  out.sample_states = std::move(paths.sample_states);
  return out;
}

Sequence forecast_context(const Sequence& full, int holdout, int lag) {
  check_value_range(full);
  Sequence context = full;
  if (holdout > 0) {
    if (full.num_frames() - holdout < lag + 1) {
      throw InputError((full.source.empty() ? full.name : full.source) + ": " + std::to_string(full.num_frames()) +
                       " frames, but --holdout " + std::to_string(holdout) + " with lags up to " + std::to_string(lag) +
                       " needs at least " + std::to_string(holdout + lag + 1));
    }
    context.values = full.values.topRows(full.num_frames() - holdout);
  }
  return context;
}

FrameForecast forecast_after(const Model& model, const RowMatrix& x, const VariationalParams& q, int steps, int samples,
                             uint64_t seed) {
  const int lag = model.config().max_lag();
  const int frames = q.num_frames();
  Forecast f = forecast_from(model.params, q.mean.bottomRows(lag), q.state_prob.row(frames - 1).transpose(), steps, samples, seed);
  // Residual carry: what the emission does not represent at the last frame stays (and drifts).
  carry_forecast_residual(x.row(frames - 1), latents_to_frames(model.params, q.mean.bottomRows(1)).row(0), model.carry_sd, &f);
  return {model.normalization.invert(f.mean), model.normalization.invert_sd(f.sd), std::move(f.states)};
}

Imputation impute_from(const Model& model, const RowMatrix& values, const VariationalParams& q, Imputer imputer) {
  const Prediction recon = reconstruct(model.params, q);
  Imputation out;
  out.recon_mean = model.normalization.invert(recon.mean);
  const RowMatrix sd = model.normalization.invert_sd(recon.sd);
  out.mean = impute_missing(values, out.recon_mean, imputer);
  // The posterior mean's sd is the reconstruction's; a residual imputer's adds the interpolated
  // residual's error, from the residual's frame-to-frame drift the fit measured.
  const auto missing = values.array().isNaN();
  const bool bridge = imputer != Imputer::kPosteriorMean && model.carry_sd.size() == sd.cols();
  out.sd = bridge ? residual_interpolation_sd(values, sd, model.carry_sd.cwiseProduct(model.normalization.scale))
                  : RowMatrix(missing.select(sd, RowMatrix::Zero(sd.rows(), sd.cols())));
  return out;
}

}  // namespace switchdyn
