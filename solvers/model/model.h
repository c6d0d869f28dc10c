#pragma once
// A fitted model: everything needed to run inference and prediction on new data.

#include <cstdint>
#include <string>
#include <vector>

#include "ceres_model/parameters.h"
#include "solvers/model/normalization.h"
#include "solvers/model/state_layer.h"

namespace switchdyn {

struct Model {
  GenerativeParams params;             // includes the ModelConfig
  Normalization normalization;
  std::vector<std::string> columns;    // the channels the model was fitted on, in order
  // Provenance, recorded in the model file.
  uint64_t seed = 0;
  std::string fit_options;             // one line, "key=value ..." of the options used
  std::string library_version;
  long training_frames = 0;
  double frame_rate = 0.0;             // of the training data after preprocessing; 0 = unknown
  // Per-channel sd (normalised units) of the emission residual's change from frame to frame on
  // the training posteriors (carried_residual_sd): the residual-carry predictor's own error
  // beyond the latent one. Empty in models of format version 1: their predictions then report
  // the latent predictor's sd.
  Eigen::VectorXd carry_sd;
  // Lag-1 regression coefficient of residual-carry's one-step errors on the training posteriors
  // (carried_error_autocorrelation): the corrected predictor's rho. 0 in models of format
  // versions 1 and 2, whose corrected predictions are then residual-carry's.
  double error_autocorrelation = 0.0;
  // Where q(s) takes its frame evidence from (FitOptions::states_from): the state layer, or,
  // when empty (StateSource::kDynamics, one state, or model format versions 1-3), the deep
  // prior's transition densities.
  ArHmm state_layer;

  const ModelConfig& config() const { return params.config; }
};

// The library's version string (from CMake's project version).
std::string library_version();

}  // namespace switchdyn
