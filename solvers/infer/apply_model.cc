#include "solvers/infer/apply_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "datasets/errors.h"

#include "datasets/hide.h"
#include "datasets/preprocess.h"
#include "solvers/evaluate/fill_combination.h"
#include "solvers/evaluate/marker_fills.h"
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

namespace {

// The combined imputer's candidates. The fills from the other markers leave NaN where they have
// nothing to go on: there the average takes the others (combine_fills), and the weights are
// fitted where every candidate has a value, so that a fallback's errors do not count against
// the method. (Also measured and left out, as they made the average worse: the residual
// regressed on the other markers' residuals, and the marker's position in the donors' frame
// splined across the gap.)
std::vector<RowMatrix> fill_candidates(const RowMatrix& values, const RowMatrix& reconstruction, int width) {
  std::vector<RowMatrix> fills{fill_with_residual_spline(values, reconstruction), fill_cubic_spline(values),
                               fill_pca_regression(values, width)};
  if (width == 3) fills.push_back(fill_rigid_body(values, rigidity_weighted_donors()));
  return fills;
}

constexpr double kValidationFraction = 0.1;
constexpr long kMinValidationEntries = 50;
constexpr double kValidationGapSeconds[2] = {0.1, 2.0};
constexpr int kValidationGapFrames[2] = {2, 30};  // without a frame rate
constexpr double kBinUpperSeconds[2] = {0.5, 1.0};
constexpr double kBinUpperFrames[2] = {15, 30};
constexpr uint64_t kValidationSeed = 0x5d1f;

}  // namespace

Imputation impute_combined(const Model& model, const Sequence& sequence, const VariationalParams& q, const InferOptions& infer) {
  const RowMatrix& values = sequence.values;
  const int width = has_xyz_triplets(sequence.columns) ? 3 : 1;
  const double rate = sequence.frame_rate > 0 ? sequence.frame_rate : model.frame_rate;
  HideOptions h;
  h.fraction = kValidationFraction;
  h.min_length = rate > 0 ? std::max(1, static_cast<int>(std::lround(kValidationGapSeconds[0] * rate))) : kValidationGapFrames[0];
  h.max_length = rate > 0 ? std::max(h.min_length, static_cast<int>(std::lround(kValidationGapSeconds[1] * rate)))
                          : kValidationGapFrames[1];
  h.seed = kValidationSeed;
  const HiddenSequence validation = hide_entries(sequence, h);
  const VariationalParams q_validation =
      infer_posteriors(model, normalise_for_model(model, {validation.sequence}), infer).front();
  const RowMatrix recon_validation = model.normalization.invert(reconstruct(model.params, q_validation).mean);
  const RowMatrix truth =
      validation.mask.select(values, RowMatrix::Constant(values.rows(), values.cols(), std::nan("")));
  std::vector<double> upper;
  for (int b = 0; b < 2; ++b) upper.push_back(rate > 0 ? kBinUpperSeconds[b] * rate : kBinUpperFrames[b]);
  const FillWeights weights = fit_fill_weights(truth, validation.sequence.values,
                                               fill_candidates(validation.sequence.values, recon_validation, width), upper);
  // Too little to learn the weights from (a short recording, few gaps): the residual spline.
  if (weights.validation_entries < kMinValidationEntries) return impute_from(model, values, q, Imputer::kResidualSpline);
  Imputation out;
  out.recon_mean = model.normalization.invert(reconstruct(model.params, q).mean);
  CombinedFill combined = combine_fills(values, fill_candidates(values, out.recon_mean, width), weights);
  if (width == 3) {
    // The average pulled towards the distances of the marker to its most rigid neighbours
    // (rolling, hiding seeds 0-9: 23.2 -> 10.4 mm median; 85_02 14.5 -> 13.0; HDM05 7.1 -> 6.9).
    ConstrainedFill constrained = constrain_marker_distances(values, combined.mean, combined.sd);
    combined.mean = std::move(constrained.mean);
    combined.sd = std::move(constrained.sd);
  }
  out.mean = std::move(combined.mean);
  out.sd = std::move(combined.sd);
  return out;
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
