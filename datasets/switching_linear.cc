#include "datasets/switching_linear.h"

#include <cmath>
#include <random>
#include <string>

#include "datasets/errors.h"

namespace switchdyn {

Eigen::MatrixXd switching_linear_map(const SwitchingLinearOptions& o) { return random_channel_map(o.num_channels, o.map_seed); }

LabelledSequence simulate_switching_linear(const SwitchingLinearOptions& o) {
  const int regimes = static_cast<int>(o.angular_speeds.size());
  if (regimes < 1 || o.decays.size() != o.angular_speeds.size()) {
    throw InputError("switching linear: give one decay per angular speed");
  }
  if (o.num_frames < 2 || o.num_channels < 2 || !(o.stay_probability >= 0.0 && o.stay_probability <= 1.0) ||
      !(o.process_sd >= 0.0) || !(o.noise_sd >= 0.0)) {
    throw InputError("switching linear: need >= 2 frames and channels, stay_probability in [0, 1], sds >= 0");
  }
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::MatrixXd map = switching_linear_map(o);
  std::vector<Eigen::Matrix2d> dynamics;
  for (int s = 0; s < regimes; ++s) {
    const double c = std::cos(o.angular_speeds[s]), n = std::sin(o.angular_speeds[s]);
    Eigen::Matrix2d a;
    a << c, -n, n, c;
    dynamics.push_back(o.decays[s] * a);
  }
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> other(1, std::max(regimes - 1, 1));

  LabelledSequence out;
  Sequence& seq = out.sequence;
  seq.name = "switching_linear";
  for (int c = 0; c < o.num_channels; ++c) seq.columns.push_back("c" + std::to_string(c));
  seq.values.resize(o.num_frames, o.num_channels);
  // Start at the first regime's stationary radius, sd / sqrt(1 - rho^2) per coordinate.
  const double start = o.process_sd / std::sqrt(std::max(1.0 - o.decays[0] * o.decays[0], 1e-6));
  Eigen::Vector2d z(start, 0.0);
  int regime = 0;
  for (int t = 0; t < o.num_frames; ++t) {
    if (t > 0) {
      if (regimes > 1 && uniform(rng) >= o.stay_probability) regime = (regime + other(rng)) % regimes;
      z = dynamics[regime] * z + o.process_sd * Eigen::Vector2d(normal(rng), normal(rng));
    }
    const Eigen::VectorXd x = map * z;
    for (int c = 0; c < o.num_channels; ++c) seq.values(t, c) = x(c) + o.noise_sd * normal(rng);
    out.labels.push_back(regime);
  }
  return out;
}

}  // namespace switchdyn
