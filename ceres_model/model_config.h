#pragma once
// Shape and variant of a switching deep VAR latent model: everything that fixes the sizes of
// its parameter blocks. Defaults are the paper's pendulum settings.

#include <string>
#include <vector>

namespace switchdyn {

// How p(z_t | z_{t-lags}, s_t = s) computes its mean and log standard deviation.
enum class TransitionType {
  kMlp,     // paper Table 1: mu = FC_s(sum_l PReLU(FC_{s,l} z_{t-l})), log sd = FC'_s(PReLU(mu))
  kGated,   // authors' public code: mu = (1 - g) * linear(z) + g * MLP(z), g = sigmoid(G h + g0)
  kLinear,  // switching linear dynamics: mu = sum_l L_{s,l} z_{t-l} + c_s, constant log sd
};

// How p(s_t | s_{t-1}, z_{t-1}) depends on the past.
enum class SwitchType {
  kRecurrent,     // eq. 2: softmax(Phi_s z_{t-1} + c_s)
  kNonRecurrent,  // softmax(c_s): a plain Markov chain (SLDS-like)
};

struct ModelConfig {
  int num_states = 2;             // S
  int latent_dim = 2;             // K
  std::vector<int> lags = {1, 2}; // distinct positive integers, e.g. {1, 2} or {1, 2, 12}
  // kGated predicts the pendulums and the CMU recordings better than kMlp (docs/results.md).
  TransitionType transition = TransitionType::kGated;
  SwitchType switching = SwitchType::kRecurrent;
  // Channels per emission parameter block (3 = one joint's x, y, z): keeps each
  // reconstruction residual touching a few rows of W rather than the whole matrix.
  int emission_group_size = 3;

  int max_lag() const;
  // Throws InputError naming the offending field.
  void validate() const;
};

std::string to_string(TransitionType type);
std::string to_string(SwitchType type);
TransitionType parse_transition_type(const std::string& text);  // "mlp" | "gated" | "linear"
SwitchType parse_switch_type(const std::string& text);          // "recurrent" | "nonrecurrent"
// "1,2,12" -> {1, 2, 12}; rejects 0, negatives, duplicates and junk, naming the option.
std::vector<int> parse_lags(const std::string& text);
std::string format_lags(const std::vector<int>& lags);

}  // namespace switchdyn
