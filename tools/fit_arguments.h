#pragma once
// The model shape and fitting options from a command's arguments, shared by `fit` and by
// `select` (which fits a grid of shapes with the same fitting options).

#include <set>
#include <string>
#include <vector>

#include "ceres_model/model_config.h"
#include "solvers/train/checkpoint.h"
#include "solvers/train/fit.h"
#include "solvers/train/restarts.h"
#include "tools/arguments.h"

namespace switchdyn {

// The settings behind `--advanced KEY=VALUE ...` (fit, select; state-posterior also infer): the
// paper's ablations and solver settings that a user of the defaults does not need. A setting
// with an empty `value` is a switch, given by its key alone.
struct AdvancedSetting {
  std::string key, value, defaults, description;
};
const std::vector<AdvancedSetting>& fit_advanced_settings();
// `switchdyn fit --advanced help`: the settings, one line each (docs/advanced.md).
void print_advanced_settings();
// The --advanced items of a command's arguments as options "--advanced KEY" of their own, each
// checked against fit_advanced_settings() (and, where `only` names any, limited to those keys).
Arguments advanced_arguments(const Arguments& a, const std::set<std::string>& only = {});

// Options that tune how a fit runs (not its shape, output or checkpointing).
const std::set<std::string>& fit_tuning_options();  // --transition, --max-rounds, --stop, --advanced, ...
const std::set<std::string>& fit_tuning_flags();    // none at present

// Everything a fit takes beyond its data and outputs: the tuning options and flags above,
// --states, --latent, --lags, --seed, --threads and --restarts.
const std::set<std::string>& fit_model_options();

// Without --latent, config->latent_dim from the data (solvers/train/latent_size.h); returns the
// line that says what was chosen and why, or "" where --latent was given.
std::string latent_dim_from_data(const Arguments& a, const std::vector<Sequence>& sequences, const FitOptions& options,
                                 ModelConfig* config);

// --advanced switching=...
SwitchType switching_from(const Arguments& a);
// --states, --latent, --lags, --transition, --advanced switching (defaults: the paper's pendulum model).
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
