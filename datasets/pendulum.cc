#include "datasets/pendulum.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "datasets/errors.h"

namespace switchdyn {

Sequence simulate_pendulum(const PendulumOptions& o) {
  if (o.num_frames < 3) throw InputError("pendulum: num_frames must be at least 3, got " + std::to_string(o.num_frames));
  if (!(o.length > 0) || !(o.time_step > 0) || !(o.gravity > 0) || o.substeps < 1 || !(o.noise_sd >= 0)) {
    throw InputError("pendulum: length, gravity and time_step must be positive, substeps >= 1, noise_sd >= 0");
  }
  const double omega2 = o.gravity / o.length;
  const double h = o.time_step / o.substeps;
  auto accel = [omega2](double theta) { return -omega2 * std::sin(theta); };

  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Sequence s;
  s.name = "pendulum";
  s.columns = {"x", "y"};
  s.frame_rate = 1.0 / o.time_step;
  s.values.resize(o.num_frames, 2);
  double theta = o.initial_angle, omega = 0.0;
  for (int t = 0; t < o.num_frames; ++t) {
    s.values(t, 0) = o.length * std::sin(theta) + o.noise_sd * noise(rng);
    s.values(t, 1) = -o.length * std::cos(theta) + o.noise_sd * noise(rng);
    for (int k = 0; k < o.substeps; ++k) {  // classic RK4 on (theta, omega)
      const double k1t = omega, k1w = accel(theta);
      const double k2t = omega + 0.5 * h * k1w, k2w = accel(theta + 0.5 * h * k1t);
      const double k3t = omega + 0.5 * h * k2w, k3w = accel(theta + 0.5 * h * k2t);
      const double k4t = omega + h * k3w, k4w = accel(theta + h * k3t);
      theta += h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t);
      omega += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
    }
  }
  return s;
}

Eigen::VectorXd pendulum_angular_velocity(const Sequence& s) {
  const int T = s.num_frames();
  if (s.num_channels() != 2 || T < 2) throw InputError(s.name + ": the pendulum needs 2 columns (x,y) and 2 frames");
  Eigen::VectorXd angle(T), velocity(T);
  for (int t = 0; t < T; ++t) angle(t) = std::atan2(s.values(t, 0), -s.values(t, 1));
  for (int t = 0; t < T; ++t) {
    const int a = std::max(t - 1, 0), b = std::min(t + 1, T - 1);
    double d = angle(b) - angle(a);
    d = std::remainder(d, 2 * M_PI);
    velocity(t) = d / (b - a);
  }
  return velocity;
}

std::vector<int> pendulum_swing_direction(const Sequence& sequence) {
  const Eigen::VectorXd velocity = pendulum_angular_velocity(sequence);
  std::vector<int> labels(velocity.size());
  for (long t = 0; t < velocity.size(); ++t) labels[t] = velocity(t) > 0 ? 1 : 0;
  return labels;
}

}  // namespace switchdyn
