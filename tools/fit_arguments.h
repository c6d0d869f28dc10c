#pragma once
// The model shape and fitting options from a command's arguments, shared by `fit` and by
// `select` (which fits a grid of shapes with the same fitting options).

#include <set>
#include <string>

#include "ceres_model/model_config.h"
#include "solvers/train/checkpoint.h"
#include "solvers/train/fit.h"
#include "solvers/train/restarts.h"
#include "tools/arguments.h"

namespace switchdyn {

// Options that tune how a fit runs (not its shape, output or checkpointing).
const std::set<std::string>& fit_tuning_options();  // --kl-weight, --max-rounds, --init, ...
const std::set<std::string>& fit_tuning_flags();    // --sampled-reconstruction, --learn-initial-priors

// Everything a fit takes beyond its data and outputs: the tuning options and flags above,
// --states, --latent, --lags, --seed, --threads, --restarts and --restart-criterion.
const std::set<std::string>& fit_model_options();

// --states, --latent, --lags, --transition, --switching (defaults: the paper's pendulum model).
ModelConfig model_config_from(const Arguments& a);
// The tuning options above, --seed and --threads.
FitOptions fit_options_from(const Arguments& a);

// --checkpoint FILE, --checkpoint-every N and --resume FILE (fit). Checks that the files can be
// written, loads the checkpoint to resume into *resume and points options->resume_from at it
// (resuming checkpoints to the same file unless --checkpoint names another).
const std::set<std::string>& fit_checkpoint_options();
void checkpoint_options_from(const Arguments& a, const RestartOptions& restarts, FitOptions* options, FitCheckpoint* resume);

// --restarts and --restart-criterion (fit and select).
RestartOptions restart_options_from(const Arguments& a);

// --seed and --threads of the commands that infer on a fitted model (infer, segment, forecast, ...).
InferOptions infer_options_from(const Arguments& a);

}  // namespace switchdyn
