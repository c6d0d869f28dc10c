#include "solvers/train/prefit.h"

#include <string>

#include "datasets/errors.h"
#include "solvers/train/initialize.h"

namespace switchdyn {

int prefit_length(const FitOptions& options, const ModelConfig& config) {
  switch (options.prefit) {
    case Prefit::kNone: return 0;
    case Prefit::kOneState: return config.num_states > 1 ? options.prefit_rounds_used() : 0;
    case Prefit::kLinear: return config.transition != TransitionType::kLinear ? options.prefit_rounds_used() : 0;
  }
  return 0;
}

// Fits the pre-fit model for settings.max_rounds rounds from *params' initialisation and
// leaves *params and *posteriors where the fit proper starts.
FitReport run_prefit(Prefit prefit, const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors) {
  if (prefit == Prefit::kLinear) {
    GenerativeParams linear = linear_part_of(*params);
    const FitReport report = run_rounds(data, ranges, settings, rng, &linear, posteriors);
    plant_linear_transitions(linear, params);
    return report;
  }
  std::vector<RowMatrix> assignment;
  for (VariationalParams& q : *posteriors) assignment.push_back(q.state_prob);
  GenerativeParams single = one_state_part_of(*params, posteriors);
  const FitReport report = run_rounds(data, ranges, settings, rng, &single, posteriors);
  spread_one_state(single, params);
  for (size_t n = 0; n < posteriors->size(); ++n) {
    (*posteriors)[n].state_prob = assignment[n];
    (*posteriors)[n].state_transition.resize(0, 0);
  }
  return report;
}

// The pre-fit's rounds followed by the fit proper's (numbered from 1), numbered through.
std::vector<RoundRecord> after_prefit(const FitReport& prefit, int prefit_rounds, std::vector<RoundRecord> main) {
  for (RoundRecord& r : main) {
    r.round += prefit_rounds;
    r.seconds += prefit.seconds;
  }
  main.insert(main.begin(), prefit.history.begin(), prefit.history.end());
  return main;
}

FitReport after_prefit(const FitReport& prefit, int prefit_rounds, FitReport main) {
  main.history = after_prefit(prefit, prefit_rounds, std::move(main.history));
  main.rounds += prefit_rounds;
  main.seconds += prefit.seconds;
  main.solver_times += prefit.solver_times;
  return main;
}

// A checkpoint of a fit with a pre-fit (always taken after it) as the fit proper's own, and
// the pre-fit's rounds. Seconds count from the pre-fit's last recorded round (not its polish).
FitCheckpoint main_phase_of(const FitCheckpoint& cp, int prefit_rounds, FitReport* prefit) {
  if (cp.next_round <= prefit_rounds) {
    throw InputError("--resume: the checkpoint was taken during the pre-fit (round " +
                     std::to_string(cp.next_round - 1) + " of " + std::to_string(prefit_rounds) + ")");
  }
  FitCheckpoint main = cp;
  main.history.clear();
  *prefit = FitReport{};
  for (const RoundRecord& r : cp.history) {
    if (r.round <= prefit_rounds) prefit->history.push_back(r);
  }
  prefit->rounds = prefit_rounds;
  prefit->seconds = prefit->history.empty() ? 0.0 : prefit->history.back().seconds;
  for (RoundRecord r : cp.history) {
    if (r.round <= prefit_rounds) continue;
    r.round -= prefit_rounds;
    r.seconds -= prefit->seconds;
    main.history.push_back(r);
  }
  main.next_round -= prefit_rounds;
  return main;
}

}  // namespace switchdyn
