#include "datasets/switching_oscillator.h"

#include <cmath>
#include <random>

#include "datasets/errors.h"

namespace switchdyn {

Eigen::MatrixXd random_channel_map(int channels, uint64_t seed) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd map(channels, 2);
  for (int r = 0; r < channels; ++r) map.row(r) << normal(rng), normal(rng);
  return map;
}

LabelledSequence simulate_switching_oscillator(const SwitchingOscillatorOptions& o) {
  const int regimes = static_cast<int>(o.angular_speeds.size());
  if (regimes < 1 || o.radii.size() != o.angular_speeds.size()) {
    throw InputError("switching oscillator: give one radius per angular speed");
  }
  if (o.num_frames < 2 || o.num_channels < 2 || o.min_duration < 1 || o.max_duration < o.min_duration) {
    throw InputError("switching oscillator: need >= 2 frames and channels and 1 <= min_duration <= max_duration");
  }
  const Eigen::MatrixXd map = random_channel_map(o.num_channels, o.map_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> duration(o.min_duration, o.max_duration);

  LabelledSequence out;
  Sequence& s = out.sequence;
  s.name = "switching_oscillator";
  for (int c = 0; c < o.num_channels; ++c) s.columns.push_back("c" + std::to_string(c));
  s.values.resize(o.num_frames, o.num_channels);
  double phase = 0.0, radius = o.radii[0];
  int regime = 0, left = duration(rng);
  for (int t = 0; t < o.num_frames; ++t) {
    if (left-- == 0) {
      regime = (regime + 1) % regimes;
      left = duration(rng) - 1;
    }
    // Radius eases towards the regime's, so the latent path stays continuous.
    radius += 0.2 * (o.radii[regime] - radius);
    phase += o.angular_speeds[regime];
    const Eigen::Vector2d z(radius * std::cos(phase), radius * std::sin(phase));
    const Eigen::VectorXd x = map * z;
    for (int c = 0; c < o.num_channels; ++c) s.values(t, c) = x(c) + o.noise_sd * normal(rng);
    out.labels.push_back(regime);
  }
  return out;
}

}  // namespace switchdyn
