#include "solvers/evaluate/metrics.h"

#include <algorithm>
#include <cmath>

#include "solvers/evaluate/state_matching.h"

namespace switchdyn {

ErrorSums& ErrorSums::operator+=(const ErrorSums& other) {
  squared_error += other.squared_error;
  squared_truth += other.squared_truth;
  count += other.count;
  return *this;
}

double ErrorSums::nrmse_percent() const {
  return squared_truth > 0 ? 100.0 * std::sqrt(squared_error / squared_truth) : std::nan("");
}

double ErrorSums::rmse() const { return count ? std::sqrt(squared_error / count) : std::nan(""); }

ErrorSums error_sums(const RowMatrix& truth, const RowMatrix& estimate, int first_row) {
  ErrorSums sums;
  for (long t = first_row; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      const double x = truth(t, c), e = estimate(t, c);
      if (std::isnan(x) || !std::isfinite(e)) continue;
      sums.squared_error += (x - e) * (x - e);
      sums.squared_truth += x * x;
      ++sums.count;
    }
  }
  return sums;
}

CalibrationSums& CalibrationSums::operator+=(const CalibrationSums& other) {
  count += other.count;
  within_95 += other.within_95;
  squared_z += other.squared_z;
  return *this;
}

double CalibrationSums::coverage_95() const { return count ? static_cast<double>(within_95) / count : std::nan(""); }

double CalibrationSums::z_rms() const { return count ? std::sqrt(squared_z / count) : std::nan(""); }

CalibrationSums calibration_sums(const RowMatrix& truth, const RowMatrix& mean, const RowMatrix& sd, int first_row) {
  CalibrationSums sums;
  for (long t = first_row; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      const double x = truth(t, c), m = mean(t, c), s = sd(t, c);
      if (std::isnan(x) || !std::isfinite(m) || !(s > 0) || !std::isfinite(s)) continue;
      const double z = (x - m) / s;
      sums.within_95 += std::abs(z) <= 1.96;
      sums.squared_z += z * z;
      ++sums.count;
    }
  }
  return sums;
}

RowMatrix persistence_forecast(const RowMatrix& truth) {
  RowMatrix out = RowMatrix::Constant(truth.rows(), truth.cols(), std::nan(""));
  for (long c = 0; c < truth.cols(); ++c) {
    double last = std::nan("");
    for (long t = 0; t < truth.rows(); ++t) {
      out(t, c) = last;
      if (!std::isnan(truth(t, c))) last = truth(t, c);
    }
  }
  return out;
}

RowMatrix constant_velocity_forecast(const RowMatrix& truth) {
  RowMatrix out = RowMatrix::Constant(truth.rows(), truth.cols(), std::nan(""));
  for (long c = 0; c < truth.cols(); ++c) {
    long last = -1, before = -1;
    for (long t = 0; t < truth.rows(); ++t) {
      if (last >= 0) {
        out(t, c) = truth(last, c);
        if (before >= 0) {
          out(t, c) += static_cast<double>(t - last) * (truth(last, c) - truth(before, c)) / static_cast<double>(last - before);
        }
      }
      if (!std::isnan(truth(t, c))) {
        before = last;
        last = t;
      }
    }
  }
  return out;
}

double matched_accuracy(const std::vector<int>& predicted, const std::vector<int>& truth, int num_states, int num_labels) {
  const size_t n = std::min(predicted.size(), truth.size());
  if (n == 0) return std::nan("");
  Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(num_states, num_labels);
  for (size_t i = 0; i < n; ++i) counts(predicted[i], truth[i]) += 1;
  const std::vector<int> label_of = max_weight_assignment(counts);
  double matched = 0.0;
  for (int s = 0; s < num_states; ++s) {
    if (label_of[s] >= 0) matched += counts(s, label_of[s]);
  }
  return matched / static_cast<double>(n);
}

std::vector<int> most_likely_states(const RowMatrix& state_prob) {
  std::vector<int> out(state_prob.rows());
  for (long t = 0; t < state_prob.rows(); ++t) {
    Eigen::Index best;
    state_prob.row(t).maxCoeff(&best);
    out[t] = static_cast<int>(best);
  }
  return out;
}

}  // namespace switchdyn
