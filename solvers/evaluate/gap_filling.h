#pragma once
// Baselines for filling missing entries channel by channel from the same channel's observed
// values: linear interpolation and a natural cubic spline through all observed samples. Before
// the first and after the last observed sample the nearest observed value is held. A channel
// with no observed value stays missing.

#include <string>

#include "datasets/sequence.h"

namespace switchdyn {

RowMatrix fill_linear(const RowMatrix& data);
RowMatrix fill_cubic_spline(const RowMatrix& data);
// A model's reconstruction corrected by its own residuals: on each channel the residual
// data - reconstruction is known where the data is observed and, being slow (what a low-rank
// emission misses of one marker changes little within a gap of a second), is interpolated
// linearly across the gaps and added back. Observed entries are returned as they are.
RowMatrix fill_with_residual_interpolation(const RowMatrix& data, const RowMatrix& reconstruction);
// The same with the residual interpolated by a natural cubic spline through every observed
// residual of the channel: the residual's slope at a gap's edges carries into the gap, as a
// spline of the data carries the marker's velocity, but on top of what the model reconstructs
// from the other channels. (Measurements of both and of the baselines:
// docs/design_measurements.md.)
RowMatrix fill_with_residual_spline(const RowMatrix& data, const RowMatrix& reconstruction);

// The sd of fill_with_residual_interpolation (and of fill_with_residual_spline, which
// interpolates the same residual) at each missing entry: the reconstruction's sd
// (posterior and observation noise) widened by the error of interpolating a residual that
// drifts by steps of sd carry_sd (per channel, the data's units): a Brownian bridge between the
// gap's observed edges, carry_sd^2 a b / (a + b) at a and b frames from them (carry_sd^2 a
// beyond the first or last observation). 0 at observed entries; a channel never observed keeps
// the reconstruction's sd. Without the bridge term the reconstruction's sd alone understates
// the error in the gaps.
RowMatrix residual_interpolation_sd(const RowMatrix& data, const RowMatrix& reconstruction_sd,
                                    const Eigen::VectorXd& carry_sd);

// How `switchdyn impute` fills a model's gaps: the weighted average of the residual spline and
// the fills from the other markers, weighted by gap length on gaps hidden in the recording itself
// (the default; impute_combined, solvers/infer/apply_model.h, as it needs the model), the
// reconstruction corrected by the residuals interpolated by a spline or linearly, or the
// reconstruction alone.
enum class Imputer { kCombined, kResidualSpline, kResidualInterpolation, kPosteriorMean };
constexpr Imputer kImputers[] = {Imputer::kCombined, Imputer::kResidualSpline, Imputer::kResidualInterpolation,
                                 Imputer::kPosteriorMean};
constexpr Imputer kDefaultImputer = Imputer::kCombined;
std::string to_string(Imputer imputer);  // combined, residual-spline, residual-interpolation, posterior-mean
Imputer parse_imputer(const std::string& text);  // InputError naming --imputer otherwise

// The data with every missing entry filled from the reconstruction by `imputer` (not kCombined:
// std::invalid_argument).
RowMatrix impute_missing(const RowMatrix& data, const RowMatrix& reconstruction,
                         Imputer imputer = Imputer::kResidualSpline);

// Causal: each missing entry takes the channel's last observed value (the next one before any).
RowMatrix fill_hold_last(const RowMatrix& data);

}  // namespace switchdyn
