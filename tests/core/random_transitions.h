#pragma once
// The model the solver tests build their problems on: two states, lags {1, 2}, a zero emission
// of `channels` channels, and each state's transition weights drawn from `normal` with `rng`,
// the fixture's own stream, which it goes on drawing from.

#include <random>

#include "ceres_model/parameters.h"

namespace switchdyn {

inline GenerativeParams random_transition_params(int latent_dim, int channels, std::mt19937_64* rng,
                                                 std::normal_distribution<double>* normal) {
  ModelConfig c;
  c.num_states = 2;
  c.latent_dim = latent_dim;
  c.lags = {1, 2};
  GenerativeParams params = GenerativeParams::zeros(c, channels);
  for (auto& block : params.transition) {
    for (double& w : block) w = (*normal)(*rng);
  }
  return params;
}

}  // namespace switchdyn
