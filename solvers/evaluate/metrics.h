#pragma once
// Scores, as defined in ../shared/datasets/README.md:
//   NRMSE% = 100 sqrt(mean (x - x^)^2) / sqrt(mean x^2) over the observed entries,
// in the units the data was given in.

#include <Eigen/Core>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct ErrorSums {
  double squared_error = 0.0;
  double squared_truth = 0.0;
  long count = 0;

  ErrorSums& operator+=(const ErrorSums& other);
  double nrmse_percent() const;
  double rmse() const;
};

// Over rows [first_row, T) where the truth is observed and the estimate finite.
ErrorSums error_sums(const RowMatrix& truth, const RowMatrix& estimate, int first_row = 0);

// Calibration of a predictive sd, over rows [first_row, T) where the truth is observed and the
// prediction finite: the share of entries within mean +- 1.96 sd (0.95 if the sd is right for
// Gaussian errors) and the root mean square of the standardised error (x - mean) / sd (1).
struct CalibrationSums {
  long count = 0;
  long within_95 = 0;
  double squared_z = 0.0;

  CalibrationSums& operator+=(const CalibrationSums& other);
  double coverage_95() const;
  double z_rms() const;
};

CalibrationSums calibration_sums(const RowMatrix& truth, const RowMatrix& mean, const RowMatrix& sd, int first_row);

// Persistence baseline x^_t = x_{t-1} (the last observed value of the channel), rows >= first_row.
RowMatrix persistence_forecast(const RowMatrix& truth);

// Constant-velocity baseline: the channel's last observed value extrapolated along the change
// from its observation before, x^_t = x_a + (t - a) (x_a - x_b) / (a - b) for the last two
// observed frames b < a < t (x^_t = x_{t-1} - x_{t-2} + x_{t-1} with no gaps); persistence where
// the channel has been observed once, NaN before.
RowMatrix constant_velocity_forecast(const RowMatrix& truth);

// Accuracy of predicted state labels against true labels under the best one-to-one matching
// of states to labels (the Hungarian assignment of solvers/evaluate/state_matching.h).
double matched_accuracy(const std::vector<int>& predicted, const std::vector<int>& truth, int num_states, int num_labels);

// Most likely state per row of a T x S probability matrix.
std::vector<int> most_likely_states(const RowMatrix& state_prob);

}  // namespace switchdyn
