#pragma once
// The forecast block of `switchdyn experiment`: recordings split in time (the first part
// fitted, the rest predicted) under the filtered protocol, where frame t is predicted from the
// frames before it only: the case of a model meeting poses and speeds it never saw. A block is
// one when it has `recording` lines:
//   [name]
//   recording PATH [SKELETON]      (one line per recording)
//   coordinates world root-relative (each recording in each; default world)
//   holdout 0.3  states 2  latent 8  lags 1,2  fps F  seeds 0 1 2   (latent: default from the data)

#include <cstdint>
#include <string>
#include <vector>

#include "solvers/variational/state_posterior_family.h"
#include "tools/experiment_config.h"

namespace switchdyn {

// The block's markdown section: a row per recording and coordinates with the test NRMSE of the
// model's own forecast (corrected), the combination with the baselines, residual-carry, the
// paper's W z^ + b, persistence, constant velocity and the reconstruction (medians over the
// seeds), and how many rows the model's own forecast wins.
std::string run_forecast_block(const DatasetSpec& d, const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet);

}  // namespace switchdyn
