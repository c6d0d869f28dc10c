#pragma once
// A synthetic switching benchmark with known states: a 2-D oscillator whose angular speed and
// radius switch between regimes (held for a random number of frames), observed through a
// fixed random linear map into D channels with Gaussian noise. The regimes are the truth a
// segmentation can be scored against.

#include <cstdint>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct SwitchingOscillatorOptions {
  int num_frames = 400;
  int num_channels = 6;
  std::vector<double> angular_speeds = {0.15, 0.45};  // radians per frame, one per regime
  std::vector<double> radii = {1.0, 0.6};
  int min_duration = 30;  // frames a regime is held, uniform in [min, max]
  int max_duration = 60;
  double noise_sd = 0.02;
  uint64_t seed = 0;      // regime durations and noise
  uint64_t map_seed = 0;  // the linear map into channels: equal across a train/test pair
};

struct LabelledSequence {
  Sequence sequence;
  std::vector<int> labels;  // regime of each frame
};

LabelledSequence simulate_switching_oscillator(const SwitchingOscillatorOptions& options);

// The simulators' fixed linear map from a 2-D latent into `channels` channels (D x 2, standard
// normal entries drawn from `seed`, row by row).
Eigen::MatrixXd random_channel_map(int channels, uint64_t seed);

}  // namespace switchdyn
