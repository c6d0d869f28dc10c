#include "ceres_model/model_config.h"

#include <algorithm>
#include <cstdlib>
#include <set>

#include "ceres_model/transition.h"
#include "datasets/errors.h"

namespace switchdyn {
namespace {

void validate_transition_size(const ModelConfig& config) {
  // Each state's transition weights are one parameter block, solved densely: the prior on them
  // and the solve's normal equations hold size^2 numbers (4,096 weights: 134 MB per state).
  constexpr int kMaxTransitionWeights = 4096;
  const int lag_count = static_cast<int>(config.lags.size());
  const int weights = TransitionLayout(config.transition, config.latent_dim, lag_count).size();
  if (weights <= kMaxTransitionWeights) return;
  int largest = 1;
  while (TransitionLayout(config.transition, largest + 1, lag_count).size() <= kMaxTransitionWeights) ++largest;
  throw InputError("--latent " + std::to_string(config.latent_dim) + ": the " + to_string(config.transition) + " transition with " +
                   std::to_string(lag_count) + " lag(s) would have " + std::to_string(weights) +
                   " weights per state, more than the " + std::to_string(kMaxTransitionWeights) +
                   " its dense per-state solves hold; use --latent " + std::to_string(largest) +
                   " or less with this transition and these lags");
}

}  // namespace

int ModelConfig::max_lag() const { return lags.empty() ? 0 : *std::max_element(lags.begin(), lags.end()); }

void ModelConfig::validate() const {
  constexpr int kMaxStates = 64, kMaxLatent = 256, kMaxLag = 10000;
  if (num_states < 1 || num_states > kMaxStates) {
    throw InputError("--states: expected an integer in 1.." + std::to_string(kMaxStates) + ", got " + std::to_string(num_states));
  }
  if (latent_dim < 1 || latent_dim > kMaxLatent) {
    throw InputError("--latent: expected an integer in 1.." + std::to_string(kMaxLatent) + ", got " + std::to_string(latent_dim));
  }
  if (lags.empty()) throw InputError("--lags: expected at least one lag, e.g. 1,2");
  std::set<int> seen;
  for (int lag : lags) {
    if (lag < 1 || lag > kMaxLag) throw InputError("--lags: each lag must be in 1.." + std::to_string(kMaxLag) + ", got " + std::to_string(lag));
    if (!seen.insert(lag).second) throw InputError("--lags: lag " + std::to_string(lag) + " is listed twice");
  }
  validate_transition_size(*this);
  if (emission_group_size < 1) throw InputError("emission_group_size: expected >= 1, got " + std::to_string(emission_group_size));
}

std::string to_string(TransitionType type) {
  switch (type) {
    case TransitionType::kMlp: return "mlp";
    case TransitionType::kGated: return "gated";
    case TransitionType::kLinear: return "linear";
  }
  return "?";
}

std::string to_string(SwitchType type) { return type == SwitchType::kRecurrent ? "recurrent" : "nonrecurrent"; }

TransitionType parse_transition_type(const std::string& text) {
  if (text == "mlp") return TransitionType::kMlp;
  if (text == "gated") return TransitionType::kGated;
  if (text == "linear") return TransitionType::kLinear;
  throw InputError("--transition: expected mlp, gated or linear, got '" + text + "'");
}

SwitchType parse_switch_type(const std::string& text) {
  if (text == "recurrent") return SwitchType::kRecurrent;
  if (text == "nonrecurrent") return SwitchType::kNonRecurrent;
  throw InputError("--switching: expected recurrent or nonrecurrent, got '" + text + "'");
}

std::vector<int> parse_lags(const std::string& text) {
  std::vector<int> lags;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') throw InputError("--lags: expected comma-separated positive integers such as 1,2, got '" + text + "'");
    if (value < 1 || value > 10000) throw InputError("--lags: each lag must be in 1..10000, got " + item);
    lags.push_back(static_cast<int>(value));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  ModelConfig check;
  check.lags = lags;
  check.validate();
  return lags;
}

std::string format_lags(const std::vector<int>& lags) {
  std::string out;
  for (size_t i = 0; i < lags.size(); ++i) out += (i ? "," : "") + std::to_string(lags[i]);
  return out;
}

}  // namespace switchdyn
