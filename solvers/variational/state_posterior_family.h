#pragma once
// Which family q(s) belongs to (FitOptions::state_posterior, InferOptions::state_posterior);
// state_posterior.h computes it.

#include <string>

namespace switchdyn {

// The family of q(s_{1:T}).
enum class StatePosterior {
  // eq. 7 of the paper: independent q(s_t), each from a forward sweep (update_state_posteriors).
  kFiltered,
  // A Markov chain q(s_{1:T}) = q(s_0) prod_t q(s_t | s_{t-1}): the optimum of the ELBO over
  // every distribution of the state path given q(z) and the noise draw (forward-backward with
  // the same per-frame factors as eq. 7). Each frame's state then also weighs the frames after
  // it, so a regime is assigned from the whole of its run, not from its first frames alone.
  kChain,
};
constexpr StatePosterior kDefaultStatePosterior = StatePosterior::kChain;
std::string to_string(StatePosterior family);
StatePosterior parse_state_posterior(const std::string& text);  // "filtered" or "chain"; InputError otherwise

}  // namespace switchdyn
