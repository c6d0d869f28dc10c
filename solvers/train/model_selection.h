#pragma once
// Choosing the number of states S and latent dimensions K (and the lags): every setting of a
// grid is fitted on the training part of each split and seed, and scored by
//  - the held-out one-step predictive log-likelihood per frame, log p(x_t | x_{<t}) with the
//    filtered protocol (solvers/infer/predict.h): a state is paid for before the frame it explains is
//    seen, so spare states cost density instead of buying it (the default criterion);
//  - the ELBO per frame of the held-out data with the generative model fixed (the data's own
//    units, so that folds with other normalisations compare; q is fitted to the held-out
//    frames themselves, so more states get more freedom to explain them),
//  - the held-out one-step NRMSE% (smoothed protocol, the default predictor),
//  - BIC on the training fit, -2 ELBO + p ln(frames), per training frame (the ELBO stands in
//    for the log-likelihood it bounds).
// The recommendation is the smallest model (fewest free parameters) whose mean score is within
// one standard error of the best mean (the one-standard-error rule): a bigger model has to beat
// the smaller ones by more than the scores' own noise. The standard error is that of the
// difference to the best, paired by split and seed: every setting is scored on the same
// held-out data, and how hard a fold's data is (which moves all settings' scores together, by
// far more than they differ on the pendulum and the simulated data) is not noise in the
// comparison. The classic unpaired rule (the best's own SE over folds) is reported beside it.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ceres_model/model_config.h"
#include "solvers/train/data_splits.h"
#include "solvers/train/fit.h"
#include "solvers/train/restarts.h"

namespace switchdyn {

enum class Criterion { kHeldoutPredictive = 0, kHeldoutElbo = 1, kHeldoutNrmse = 2, kBic = 3 };
constexpr int kNumCriteria = 4;
std::string to_string(Criterion criterion);           // "predictive", "elbo", "nrmse", "bic"
std::string describe(Criterion criterion);            // "held-out predictive log-lik. per frame", ...
Criterion parse_criterion(const std::string& text);  // InputError naming --criterion
bool higher_is_better(Criterion criterion);

// Free parameters of a model of this shape on `channels` channels (softmax logits counted
// S - 1 per row; the switching blocks vanish for S = 1).
long count_free_parameters(const ModelConfig& config, int channels, bool learn_initial_priors = false);

// The one-standard-error rule: `best` has the best mean; `chosen` the least complexity among
// those within one SE (the best's) of it, ties to the lower index. NaN means are skipped.
struct OneSeChoice {
  int best = -1, chosen = -1;
  double threshold = 0.0;  // the best mean minus (or plus) its SE
};
OneSeChoice one_standard_error_rule(const std::vector<double>& mean, const std::vector<double>& se,
                                    const std::vector<long>& complexity, bool higher_is_better);

// The paired rule: scores[g][r] is setting g's score on replicate r (the same split and seed for
// every g; NaN: missing, left out of that pair). within[g]: the setting
// is no worse than the best by more than one SE of their paired difference.
struct PairedChoice {
  int best = -1, chosen = -1;
  std::vector<bool> within;
};
PairedChoice paired_one_standard_error_rule(const std::vector<std::vector<double>>& scores,
                                            const std::vector<long>& complexity, bool higher_is_better);

struct HeldoutScores {
  // Mean over predicted frames (t >= max(lags)) of log p(x_t | x_{<t}), filtered protocol
  // (predictive_log_density, solvers/infer/predict.h), in the data's units.
  double predictive_per_frame = 0.0;
  double elbo_per_frame = 0.0;
  double nrmse_percent = 0.0;
};
// Inference on the held-out sequences with the model fixed (the predictive score costs a
// filtered pass, one small inference per frame).
HeldoutScores score_heldout(const Model& model, const std::vector<Sequence>& test, const InferOptions& options);

struct SelectionOptions {
  FitOptions fit;        // seed: the first seed; num_threads: per fit
  InferOptions infer;
  // Fits per setting and split (seeds fit.seed, fit.seed + 1, ...), their scores averaged: with
  // one fit the seed, not the data, can decide which setting wins (docs/model_selection.md).
  int seeds = 3;
  RestartOptions restarts;  // fit_with_restarts per fit (restarts.restarts > 1)
  int jobs = 1;          // fits run at once
  // After each fit (from the thread that ran it, one at a time): done so far, of total.
  std::function<void(int done, int total)> on_fit;
};

struct ReplicateScore {
  int setting = 0, split = 0;
  uint64_t seed = 0;
  double score[kNumCriteria] = {0, 0, 0, 0};
  double train_elbo = 0.0;
  double seconds = 0.0;
};

struct SettingSummary {
  ModelConfig config;
  long parameters = 0;
  int replicates = 0;
  double mean[kNumCriteria] = {0, 0, 0, 0};
  double se[kNumCriteria] = {0, 0, 0, 0};  // sd over replicates / sqrt(replicates)
};

struct SelectionResult {
  std::vector<SettingSummary> settings;
  std::vector<ReplicateScore> replicates;
  std::vector<std::string> split_names;
  PairedChoice choice[kNumCriteria];       // the recommendation (paired rule)
  OneSeChoice unpaired_choice[kNumCriteria];  // the classic rule, for comparison
  // Why the criterion's recommendation is what it is, in one sentence.
  std::string explanation(Criterion criterion) const;
};

// The grid: every S x K x lags, with the other fields of `base`.
std::vector<ModelConfig> selection_grid(const ModelConfig& base, const std::vector<int>& states,
                                        const std::vector<int>& latent, const std::vector<std::vector<int>>& lags);

SelectionResult run_selection(const std::vector<DataSplit>& splits, const std::vector<ModelConfig>& grid,
                              const SelectionOptions& options);

// "S=2 K=2 lags {1,2}"
std::string describe_setting(const ModelConfig& config);

}  // namespace switchdyn
