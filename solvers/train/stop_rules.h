// When a run of rounds ends or rolls a round back: the ELBO's convergence rule and the guard
// against a round whose ELBO collapsed.
#ifndef SWITCHDYN_SOLVERS_TRAIN_STOP_RULES_H_
#define SWITCHDYN_SOLVERS_TRAIN_STOP_RULES_H_

#include <vector>

#include "solvers/train/rounds.h"

namespace switchdyn {

// Stops when the mean ELBO per entry of the last `window` rounds is no better than that of
// the window before by more than the tolerance or than one standard error of the difference.
bool converged(const std::vector<RoundRecord>& history, const RoundSettings& settings);

// Scale of the trust radius after each consecutive rollback.
constexpr double kRollbackRadiusScale = 0.1;

// Whether `now` fell so far below the round before (or elbo_before, for the first round) that
// the round is rolled back.
bool collapsed(const std::vector<RoundRecord>& history, double elbo_before, const ElboTerms& now);

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_STOP_RULES_H_
