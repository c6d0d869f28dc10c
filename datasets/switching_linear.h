#pragma once
// Data from the switching linear model class itself: a 2-D latent whose linear dynamics
// z_t = rho_s R(omega_s) z_{t-1} + N(0, process_sd^2 I) switch by a sticky Markov chain
// (stay with stay_probability, else move to one of the other regimes uniformly), observed
// through a fixed random linear map into D channels with Gaussian noise. Unlike the
// switching oscillator, the regimes' latent paths overlap in space (each is a stationary
// noisy spiral around 0), so a state can only be told apart by how the latent moves, and a
// nonlinear transition cannot stand in for a switch by looking at where the latent is.

#include <cstdint>
#include <vector>

#include "datasets/switching_oscillator.h"

namespace switchdyn {

struct SwitchingLinearOptions {
  int num_frames = 600;
  int num_channels = 6;
  std::vector<double> angular_speeds = {0.1, 0.4, 0.8};  // omega_s, radians per frame
  std::vector<double> decays = {0.99, 0.97, 0.95};        // rho_s, per frame
  double process_sd = 0.05;
  double stay_probability = 0.98;  // mean regime duration 1 / (1 - p) frames
  double noise_sd = 0.02;
  uint64_t seed = 0;      // states, process and observation noise
  uint64_t map_seed = 0;  // the linear map into channels
};

LabelledSequence simulate_switching_linear(const SwitchingLinearOptions& options);

// The simulator's map from the latent to the channels (D x 2), from map_seed.
Eigen::MatrixXd switching_linear_map(const SwitchingLinearOptions& options);

}  // namespace switchdyn
