#include "solvers/train/validated_rounds.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "datasets/errors.h"
#include "solvers/train/ar_hmm.h"
#include "solvers/train/restarts.h"

namespace switchdyn {

namespace {

// Thrown from the round callback once the checks have stopped improving.
struct ChecksDone {};

}  // namespace

ValidationSplit split_for_validation(const std::vector<Sequence>& sequences, const ModelConfig& config, double held_out_share) {
  const int min_held_out = config.max_lag() + 3, min_kept = config.max_lag() + 1;
  ValidationSplit split;
  for (const Sequence& s : sequences) {
    const int held = static_cast<int>(std::lround(held_out_share * s.num_frames()));
    const int kept = s.num_frames() - held;
    const bool usable = held >= min_held_out && kept >= min_kept &&
                        !s.values.bottomRows(held).array().isNaN().all() && !s.values.topRows(kept).array().isNaN().all();
    if (!usable) {
      split.first_parts.push_back(s);
      continue;
    }
    split.first_parts.push_back(frames_of(s, 0, kept, ""));
    split.held_out.push_back(frames_of(s, kept, kept + held, "_held_out"));
  }
  if (split.held_out.empty()) {
    throw InputError("--stop validation: no training sequence is long enough to hold out its last " +
                     std::to_string(static_cast<int>(std::lround(100 * held_out_share))) + "% (at least " +
                     std::to_string(min_held_out) + " frames held out and " + std::to_string(min_kept) +
                     " kept, with observed values in both); use --stop elbo");
  }
  return split;
}

std::vector<int> checked_rounds(const ValidationSchedule& schedule, int max_rounds) {
  std::vector<int> rounds;
  for (int r : schedule.checks) {
    if (r <= max_rounds) rounds.push_back(r);
  }
  if (rounds.empty()) rounds.push_back(max_rounds);
  return rounds;
}

bool check_due(const std::vector<int>& rounds, int round, size_t* next) {
  if (*next >= rounds.size() || round < rounds[*next]) return false;
  while (*next < rounds.size() && rounds[*next] <= round) ++*next;
  return true;
}

std::vector<ValidationCheck> validation_checks(const std::vector<Sequence>& sequences, const ModelConfig& config,
                                               const FitOptions& options, const ValidationSchedule& schedule) {
  const std::vector<int> rounds = checked_rounds(schedule, options.max_rounds);
  const ValidationSplit split = split_for_validation(sequences, config, schedule.held_out_share);
  std::vector<const RowMatrix*> raw;
  for (const Sequence& s : split.first_parts) raw.push_back(&s.values);
  Model scored;  // what fit_model would return at each check, less the carried-residual statistics
  scored.columns = sequences.front().columns;
  scored.normalization = Normalization::compute(raw, options.normalization);
  if (uses_state_layer(config, options)) {
    std::vector<RowMatrix> normalised;
    for (const RowMatrix* x : raw) normalised.push_back(scored.normalization.apply(*x));
    scored.state_layer = fit_state_layer(normalised, sequences.front().frame_rate, config, options).model;
  }

  std::vector<ValidationCheck> checks;
  double best = std::numeric_limits<double>::infinity();
  int worse_in_a_row = 0;
  FitOptions first = options;
  first.stop = StopRule::kElbo;
  first.min_rounds = first.max_rounds = rounds.back();
  first.checkpoint_path.clear();
  first.checkpoint_every = 0;
  // No checkpoints of the checks: a resumed fit redoes them (they are deterministic) and resumes
  // the final fit. An interrupt during them ends the fit at the end of the round, pre-fit
  // included, with nothing written: there is no final fit yet to resume.
  first.interrupt = nullptr;
  first.resume_from = nullptr;
  const volatile std::sig_atomic_t* interrupt = options.interrupt;
  first.on_round = [interrupt](int round, const ElboTerms&, double) {  // progress is the final fit's
    if (interrupt && *interrupt) {
      throw FitInterrupted("interrupted during the validation checks (round " + std::to_string(round) +
                               " of their fit), before the final fit",
                           round, false);
    }
  };
  size_t next = 0;
  first.on_model = [&](int round, const GenerativeParams& params) {
    if (!check_due(rounds, round, &next)) return;
    scored.params = params;
    double nrmse = std::nan("");
    try {
      nrmse = training_prediction_nrmse(scored, split.held_out, options);
    } catch (const std::runtime_error&) {
      // inference that fails on the held-out ends scores the count as unusable
    }
    checks.push_back({round, nrmse});
    if (std::isfinite(nrmse) && nrmse < best) {
      best = nrmse;
      worse_in_a_row = 0;
    } else if (++worse_in_a_row >= schedule.patience) {
      throw ChecksDone{};
    }
  };
  try {
    fit_model(split.first_parts, config, first);
  } catch (const ChecksDone&) {
  }
  return checks;
}

int chosen_rounds(const std::vector<ValidationCheck>& checks) {
  int chosen = 0;
  double best = std::numeric_limits<double>::infinity();
  for (const ValidationCheck& c : checks) {
    if (std::isfinite(c.nrmse) && c.nrmse < best) {
      best = c.nrmse;
      chosen = c.rounds;
    }
  }
  if (chosen == 0) {
    throw std::runtime_error("--stop validation: inference on the held-out ends failed after every checked round; use --stop elbo");
  }
  return chosen;
}

FitResult fit_with_validated_rounds(const std::vector<Sequence>& sequences, const ModelConfig& config,
                                    const FitOptions& options, const ValidationSchedule& schedule) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ValidationCheck> checks = validation_checks(sequences, config, options, schedule);
  FitOptions final_fit = options;
  final_fit.stop = StopRule::kElbo;
  final_fit.min_rounds = final_fit.max_rounds = chosen_rounds(checks);
  FitResult result = fit_model(sequences, config, final_fit);
  result.report.validation = checks;
  result.report.validated_rounds = final_fit.max_rounds;
  result.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.model.fit_options = options.describe() + " validated_rounds=" + std::to_string(final_fit.max_rounds);
  return result;
}

}  // namespace switchdyn
