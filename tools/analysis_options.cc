#include "tools/analysis_options.h"

namespace switchdyn {

const std::set<std::string>& model_command_options() {
  static const std::set<std::string> options = {"--seed", "--threads"};
  return options;
}

const std::set<std::string>& inference_options() {
  static const std::set<std::string> options = {"--protocol", "--predictor", "--seed", "--threads", "--advanced"};
  return options;
}

PredictionProtocol protocol_from(const Arguments& a) { return parse_prediction_protocol(a.text_or("--protocol", "smoothed")); }

Predictor predictor_from(const Arguments& a) { return parse_predictor(a.text_or("--predictor", "combined")); }

const std::set<std::string>& segment_options() {
  static const std::set<std::string> options = {"--method", "--min-duration"};
  return options;
}

SegmentSettings segment_settings_from(const Arguments& a) {
  SegmentSettings s;
  const std::string method = a.text_or("--method", "marginal");
  if (method != "marginal" && method != "viterbi") throw UsageError("--method: expected marginal or viterbi, got '" + method + "'");
  s.viterbi = method == "viterbi";
  s.min_duration = static_cast<int>(a.integer_or("--min-duration", s.min_duration, 1, 1000000));
  return s;
}

const std::set<std::string>& generate_options() {
  static const std::set<std::string> options = {"--state", "--steps", "--samples"};
  return options;
}

GenerateOptions generate_options_from(const Arguments& a, const ModelConfig& config) {
  GenerateOptions o;
  o.steps = static_cast<int>(a.integer_or("--steps", o.steps, 1, 10000000));
  o.fixed_state = static_cast<int>(a.integer_or("--state", o.fixed_state, -1, config.num_states - 1));
  o.samples = static_cast<int>(a.integer_or("--samples", o.samples, 0, 100000));
  o.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  return o;
}

const std::set<std::string>& forecast_options() {
  static const std::set<std::string> options = {"--steps", "--samples", "--holdout"};
  return options;
}

ForecastSettings forecast_settings_from(const Arguments& a) {
  ForecastSettings s;
  s.samples = static_cast<int>(a.integer_or("--samples", s.samples, 2, 1000000));
  s.holdout = static_cast<int>(a.integer_or("--holdout", s.holdout, 0, 10000000));
  s.steps = static_cast<int>(a.integer_or("--steps", s.holdout > 0 ? s.holdout : s.steps, 1, 10000000));
  s.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  return s;
}

const std::set<std::string>& impute_options() {
  static const std::set<std::string> options = {"--imputer"};
  return options;
}

Imputer imputer_from(const Arguments& a) {
  // Combined by default: on the rolling recording's hidden gaps it is more accurate than the
  // residual spline alone and than every baseline (docs/results.md).
  return parse_imputer(a.text_or("--imputer", to_string(kDefaultImputer)));
}

}  // namespace switchdyn
