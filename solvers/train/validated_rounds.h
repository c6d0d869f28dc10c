#pragma once
// StopRule::kValidation (fit --stop validation): the number of rounds of the fit proper chosen
// by one-step prediction on held-out data, then a fit on all of the data for that many rounds.
// The last held_out_share of each training sequence is held out; the first parts are fitted
// with the options given, and after each round count in `checks` the model then is scored by
// inference on the held-out ends (the same smoothed protocol and predictor as `infer`). The
// count with the lowest error is chosen (the smaller on a tie); the checks stop once `patience`
// in a row are worse than the best. Costs the first parts' fit up to the last check needed plus
// the final fit: several times an ELBO-stopped fit where the chosen count is high.

#include <vector>

#include "datasets/sequence.h"
#include "solvers/train/fit.h"

namespace switchdyn {

struct ValidationSchedule {
  std::vector<int> checks = {5, 10, 20, 40, 80};  // rounds of the fit proper, increasing
  int patience = 3;
  double held_out_share = 0.15;
};

// The sequences' held-out ends (empty where a sequence is too short to give one: fewer than
// max lag + 3 frames held out, or fewer than max lag + 1 left) and first parts (whole where none
// is held out). InputError when no sequence gives a held-out end.
struct ValidationSplit {
  std::vector<Sequence> first_parts, held_out;
};
ValidationSplit split_for_validation(const std::vector<Sequence>& sequences, const ModelConfig& config, double held_out_share);

// The schedule's checks up to max_rounds (FitOptions::max_rounds caps them; min_rounds is the
// ELBO rule's and does not apply), or max_rounds alone where every check is beyond it.
std::vector<int> checked_rounds(const ValidationSchedule& schedule, int max_rounds);

// Whether the model after `round` rounds of the fit proper is due a check: at the first round
// at or after the next count of `rounds` (ascending) not yet checked. A round rolled back (its
// ELBO collapsed) never reaches the hook, so a count it held is checked at the next round that
// got through, once, and *next then moves past every count up to `round`.
bool check_due(const std::vector<int>& rounds, int round, size_t* next);

// The checks of the first parts' fit, in order; the chosen count is the lowest finite one's.
std::vector<ValidationCheck> validation_checks(const std::vector<Sequence>& sequences, const ModelConfig& config,
                                               const FitOptions& options, const ValidationSchedule& schedule = {});
int chosen_rounds(const std::vector<ValidationCheck>& checks);  // runtime_error where none is finite

// What fit_model does under StopRule::kValidation; the report carries the checks.
FitResult fit_with_validated_rounds(const std::vector<Sequence>& sequences, const ModelConfig& config,
                                    const FitOptions& options, const ValidationSchedule& schedule = {});

}  // namespace switchdyn
