// What the round's own Levenberg-Marquardt solves (transition_weight_solver.h,
// banded_variational_solver.h) share with Ceres' trust-region minimizer, which solved these
// problems before them: its default tolerances and its Levenberg-Marquardt radius rule, so
// that their steps are the ones Ceres took.
#ifndef SWITCHDYN_SOLVERS_TRAIN_LEVENBERG_MARQUARDT_H_
#define SWITCHDYN_SOLVERS_TRAIN_LEVENBERG_MARQUARDT_H_

#include <algorithm>
#include <cmath>

namespace switchdyn::levenberg_marquardt {

// Ceres' Solver::Options defaults.
constexpr double kMinDiagonal = 1e-6, kMaxDiagonal = 1e32;  // the damping's J^T J diagonal, clamped
constexpr double kMaxRadius = 1e16, kMinRadius = 1e-32;
constexpr double kMinRelativeDecrease = 1e-3;  // of the cost against the model's, to accept a step
constexpr double kParameterTolerance = 1e-8;
constexpr double kFunctionTolerance = 1e-6;
constexpr double kGradientTolerance = 1e-10;

// The radius grows with a good step's quality and halves, then quarters..., with each
// rejection in a row.
class TrustRegion {
 public:
  explicit TrustRegion(double radius) : radius_(std::clamp(radius, 1e-8, 1e8)) {}
  double radius() const { return radius_; }
  void accepted(double quality) {
    radius_ = std::min(kMaxRadius, radius_ / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3)));
    decrease_factor_ = 2.0;
  }
  void rejected() {
    radius_ /= decrease_factor_;
    decrease_factor_ *= 2.0;
  }

 private:
  double radius_, decrease_factor_ = 2.0;
};

}  // namespace switchdyn::levenberg_marquardt

#endif  // SWITCHDYN_SOLVERS_TRAIN_LEVENBERG_MARQUARDT_H_
