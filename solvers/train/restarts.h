#pragma once
// Several independent fits from different seeds, keeping the best: the rounds reach different
// local optima from different draws. "Best" is by default the lowest one-step prediction error
// on the training data (inference on it with the model fixed, smoothed protocol, infer's
// default predictor), not the training ELBO: across fits of the same data the training ELBO
// does not follow the test error, while this error does, and the smoothed protocol ranks fits
// about as well as the filtered one at a fraction of its cost (the filtered protocol refines a
// window at every frame). (Measurements: docs/model_selection.md.)
// Restarts whose ELBO is clearly behind early on are stopped there (screening), so that most of
// the time goes to the promising ones. The report says how much the restarts disagree.

#include <cstdint>
#include <string>
#include <vector>

#include "solvers/train/fit.h"

namespace switchdyn {

struct RestartScreening {
  // At this round (or the kept fit's last, if it stopped sooner) a restart whose ELBO per
  // observed entry, averaged over the last convergence_window rounds, is below the best
  // completed fit's at the same round by more than `margin` is stopped. 0 rounds: never.
  int round = 20;
  double margin = 0.05;  // nats per observed entry
};

enum class RestartCriterion {
  kTrainingPrediction,  // lowest one-step NRMSE on the training data, smoothed protocol (default)
  kTrainingElbo,        // highest final training ELBO
};
RestartCriterion parse_restart_criterion(const std::string& text);  // "prediction" | "elbo"

struct RestartOptions {
  int restarts = 1;
  RestartCriterion criterion = RestartCriterion::kTrainingPrediction;
  RestartScreening screening;
};

struct RestartReport {
  RestartCriterion criterion = RestartCriterion::kTrainingPrediction;
  std::vector<uint64_t> seeds;
  std::vector<double> elbos;        // final ELBO of each restart (at the stop, when screened out)
  // One-step NRMSE % on the training data (smoothed protocol), of the completed restarts under
  // kTrainingPrediction (NaN otherwise, for a screened-out one, and where its inference failed).
  std::vector<double> training_prediction_nrmse;
  std::vector<bool> screened_out;   // stopped early by the screening
  int best = 0;                     // index of the kept restart
  // Agreement of each completed restart's most likely training states with the kept one's,
  // after matching states one-to-one (1 for the kept one; NaN for a screened-out one).
  std::vector<double> state_agreement;

  double elbo_spread() const;  // max - min over the completed restarts
  int completed() const;
  std::string BriefReport() const;
};

// Seed of restart `index` of a fit with seed `seed`: seed itself for the first, then spaced so
// that the restarts of nearby seeds (0, 1, 2, ...) never share a draw.
uint64_t restart_seed(uint64_t seed, int index);

// The one-step NRMSE % of `model` on `sequences` (its training data), the model fixed, smoothed
// protocol.
double training_prediction_nrmse(const Model& model, const std::vector<Sequence>& sequences, const FitOptions& options);

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            const RestartOptions& restarts, RestartReport* report = nullptr);

}  // namespace switchdyn
