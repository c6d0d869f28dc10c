#pragma once
// The options of the commands that apply a fitted model (infer, segment, generate, forecast,
// impute): their names, defaults and validation, shared by the CLI and the Python module.

#include <cstdint>
#include <set>
#include <string>

#include "ceres_model/model_config.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/infer/generate.h"
#include "solvers/infer/predict.h"
#include "tools/arguments.h"

namespace switchdyn {

// --seed and --threads, accepted by every command that infers on a fitted model.
const std::set<std::string>& model_command_options();

// infer: --protocol smoothed|filtered, --predictor, --seed, --threads, --state-posterior.
const std::set<std::string>& inference_options();
PredictionProtocol protocol_from(const Arguments& a);  // default smoothed
Predictor predictor_from(const Arguments& a);          // default corrected

// segment: --method marginal|viterbi, --min-duration N.
struct SegmentSettings {
  bool viterbi = false;
  int min_duration = 1;
};
const std::set<std::string>& segment_options();
SegmentSettings segment_settings_from(const Arguments& a);

// generate: --steps, --state (-1: switching), --samples and --seed.
const std::set<std::string>& generate_options();
GenerateOptions generate_options_from(const Arguments& a, const ModelConfig& config);

// forecast: --steps (default: --holdout, else 30), --samples, --holdout and --seed.
struct ForecastSettings {
  int steps = 30;
  int samples = 200;
  int holdout = 0;
  uint64_t seed = 0;
};
const std::set<std::string>& forecast_options();
ForecastSettings forecast_settings_from(const Arguments& a);

// impute: --imputer (default combined).
const std::set<std::string>& impute_options();
Imputer imputer_from(const Arguments& a);

}  // namespace switchdyn
