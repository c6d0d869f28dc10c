#pragma once
// Built-in example: a frictionless single pendulum, theta'' + (g / length) sin(theta) = 0,
// observed as the 2-D bob position (x = L sin theta, y = -L cos theta), with an optional
// Gaussian observation noise. Integrated with RK4 on a fine sub-step.

#include <cstdint>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct PendulumOptions {
  int num_frames = 400;
  double length = 1.0;          // rod length (m)
  double gravity = 9.81;        // m/s^2
  double time_step = 0.05;      // seconds between frames
  double initial_angle = 1.0;   // radians, released at rest
  double noise_sd = 0.0;        // observation noise on x and y
  int substeps = 20;            // RK4 steps per frame
  uint64_t seed = 0;            // seeds the observation noise
};

// Columns "x,y"; frame_rate = 1 / time_step.
Sequence simulate_pendulum(const PendulumOptions& options);

// Angular velocity of the bob seen from the pivot, by central differences of atan2(x, -y):
// its sign is the swing direction (the pendulum's true discrete state).
Eigen::VectorXd pendulum_angular_velocity(const Sequence& sequence);

// Per frame, 1 where the angular velocity is positive, else 0: the true state labels.
std::vector<int> pendulum_swing_direction(const Sequence& sequence);

}  // namespace switchdyn
