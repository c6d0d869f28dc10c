#include "solvers/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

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

double matched_accuracy(const std::vector<int>& predicted, const std::vector<int>& truth, int num_states, int num_labels) {
  const size_t n = std::min(predicted.size(), truth.size());
  if (n == 0) return std::nan("");
  Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(num_states, num_labels);
  for (size_t i = 0; i < n; ++i) counts(predicted[i], truth[i]) += 1;
  double best = 0.0;
  const int size = std::max(num_states, num_labels);
  auto count_at = [&](int s, int l) { return s < num_states && l < num_labels ? counts(s, l) : 0.0; };
  if (size <= 8) {
    std::vector<int> perm(size);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      double matched = 0.0;
      for (int s = 0; s < size; ++s) matched += count_at(s, perm[s]);
      best = std::max(best, matched);
    } while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    Eigen::MatrixXd c = counts;
    for (int step = 0; step < std::min(num_states, num_labels); ++step) {
      Eigen::Index s, l;
      const double v = c.maxCoeff(&s, &l);
      best += v;
      c.row(s).setConstant(-1);
      c.col(l).setConstant(-1);
    }
  }
  return best / static_cast<double>(n);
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
