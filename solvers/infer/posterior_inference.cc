#include "solvers/train/fit.h"

// Inference on new data: the rounds of fitting with the generative blocks held constant.

#include <stdexcept>
#include <string>

#include "datasets/errors.h"
#include "solvers/model/value_range.h"
#include "solvers/train/ar_hmm.h"
#include "solvers/train/initialize.h"
#include "solvers/train/rounds.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {
namespace {

// Rounds of inference: the generative blocks held, one joint variational problem per sequence.
RoundSettings inference_settings(const InferOptions& options,
                                 std::function<void(int, const ElboTerms&, double)> on_round) {
  RoundSettings settings{options.max_rounds, options.min_rounds, options.iterations_per_round,
                         options.convergence_window, options.elbo_tolerance, options.kl_weight,
                         options.sampled_reconstruction, false, false, SolveStrategy::kJoint, options.num_threads,
                         0.0, std::move(on_round)};
  settings.min_state_weight = options.min_state_weight;
  settings.state_posterior = options.state_posterior;
  return settings;
}

}  // namespace

std::vector<RowMatrix> normalise_for_model(const Model& model, const std::vector<Sequence>& sequences) {
  std::vector<RowMatrix> out;
  for (const Sequence& s : sequences) {
    const std::string where = s.source.empty() ? s.name : s.source;
    if (s.columns != model.columns) {
      std::string detail = std::to_string(s.num_channels()) + " columns, the model has " + std::to_string(model.columns.size());
      for (size_t c = 0; c < std::min(s.columns.size(), model.columns.size()); ++c) {
        if (s.columns[c] != model.columns[c]) {
          detail = "column " + std::to_string(c + 1) + " is '" + s.columns[c] + "', the model expects '" + model.columns[c] + "'";
          break;
        }
      }
      throw InputError(where + ": channels do not match the model (" + detail + ")");
    }
    if (s.num_frames() < model.config().max_lag() + 1) {
      throw InputError(where + ": " + std::to_string(s.num_frames()) + " frames, but the model's lags need at least " +
                       std::to_string(model.config().max_lag() + 1));
    }
    check_value_range(s);
    out.push_back(model.normalization.apply(s.values));
    check_normalised_range(s, out.back());
  }
  return out;
}

VariationalParams initial_model_posterior(const Model& model, const RowMatrix& normalised, bool causal) {
  VariationalParams q = initial_posterior(model.params, normalised, causal);
  if (!model.state_layer.empty()) q.state_evidence = ar_hmm_log_evidence(model.state_layer, normalised);
  return q;
}

std::vector<VariationalParams> infer_posteriors(const Model& model, const std::vector<RowMatrix>& normalised,
                                                const InferOptions& options, FitReport* report) {
  GenerativeParams params = model.params;  // held constant; a copy keeps the model untouched
  std::vector<VariationalParams> posteriors;
  std::vector<RangeOfFrames> ranges;
  for (const RowMatrix& x : normalised) {
    posteriors.push_back(initial_model_posterior(model, x));
    const RowMatrix z = posteriors.back().mean;
    update_state_posteriors(options.state_posterior, params, z, &posteriors.back());
    ranges.push_back({0, static_cast<int>(x.rows())});
  }
  std::mt19937_64 rng(options.seed);
  FitReport r = run_rounds(pointers(normalised), ranges, inference_settings(options, options.on_round), &rng, &params,
                           &posteriors);
  if (r.numerical_failure) throw std::runtime_error("inference: " + r.stop_reason + "; is the data far outside the training range?");
  if (report) *report = r;
  return posteriors;
}

void refine_posterior_range(const Model& model, const RowMatrix& normalised, int first_free, int end,
                            const InferOptions& options, VariationalParams* posterior) {
  GenerativeParams params = model.params;
  std::vector<VariationalParams> posteriors{*posterior};
  std::mt19937_64 rng(options.seed + static_cast<uint64_t>(end));
  const FitReport r = run_rounds({&normalised}, {{first_free, end}}, inference_settings(options, nullptr), &rng, &params,
                                 &posteriors);
  if (r.numerical_failure) throw std::runtime_error("filtered inference at frame " + std::to_string(end) + ": " + r.stop_reason);
  *posterior = std::move(posteriors.front());
}

}  // namespace switchdyn
