// The pre-fit: a simpler model (one state, or each transition's linear part) fitted for the
// first rounds, whose result the fit proper starts from; and how its rounds and checkpoints are
// numbered through with the fit proper's.
#ifndef SWITCHDYN_SOLVERS_TRAIN_PREFIT_H_
#define SWITCHDYN_SOLVERS_TRAIN_PREFIT_H_

#include <random>
#include <vector>

#include "solvers/train/rounds.h"

namespace switchdyn {

// Rounds of the pre-fit that apply to this model (0 where the pre-fit model is the model).
int prefit_length(const FitOptions& options, const ModelConfig& config);

// Fits the pre-fit model for settings.max_rounds rounds from *params' initialisation and
// leaves *params and *posteriors where the fit proper starts.
FitReport run_prefit(Prefit prefit, const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors);

// The pre-fit's rounds followed by the fit proper's (numbered from 1), numbered through.
std::vector<RoundRecord> after_prefit(const FitReport& prefit, int prefit_rounds, std::vector<RoundRecord> main);
FitReport after_prefit(const FitReport& prefit, int prefit_rounds, FitReport main);

// A checkpoint of a fit with a pre-fit (always taken after it) as the fit proper's own, and
// the pre-fit's rounds. Seconds count from the pre-fit's last recorded round (not its polish).
FitCheckpoint main_phase_of(const FitCheckpoint& cp, int prefit_rounds, FitReport* prefit);

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_PREFIT_H_
