#include "solvers/infer/forecast_combination.h"

#include <cmath>
#include <stdexcept>

namespace switchdyn {

Eigen::VectorXd CombinedForecast::mean_weights() const {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(weights.cols());
  long rows = 0;
  for (long t = 0; t < weights.rows(); ++t) {
    if (weights.row(t).sum() == 0.0) continue;  // rows before the first forecast
    sum += weights.row(t).transpose();
    ++rows;
  }
  return rows ? Eigen::VectorXd(sum / static_cast<double>(rows)) : sum;
}

namespace {

// Weights inversely proportional to the discounted errors; all of it to the first forecaster
// before any error is measured, and to the forecasters whose error is exactly 0. The errors are
// taken relative to the smallest before the power: squared errors are in the data's units
// squared, and in units of 1e90 their inverse squares underflow to 0 (weights 0/0).
Eigen::VectorXd inverse_error_weights(const Eigen::VectorXd& errors, bool measured, double exponent) {
  const long n = errors.size();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  if (!measured) {
    w(0) = 1.0;
    return w;
  }
  const long zeros = (errors.array() == 0.0).count();
  const double smallest = errors.minCoeff();
  for (long f = 0; f < n; ++f) w(f) = zeros ? (errors(f) == 0.0 ? 1.0 : 0.0) : std::pow(errors(f) / smallest, -exponent);
  return w / w.sum();
}

}  // namespace

CombinedForecast combine_forecasts(const RowMatrix& data, const std::vector<const RowMatrix*>& forecasts,
                                   const std::vector<const RowMatrix*>& sds, int first_row,
                                   const CombinationOptions& options) {
  const long T = data.rows(), D = data.cols(), F = static_cast<long>(forecasts.size());
  if (F == 0 || sds.size() != forecasts.size() || !sds[0]) {
    throw std::invalid_argument("combine_forecasts: needs forecasts, one sd entry each, and the first forecaster's sd");
  }
  for (long f = 0; f < F; ++f) {
    const bool shape = forecasts[f]->rows() == T && forecasts[f]->cols() == D &&
                       (!sds[f] || (sds[f]->rows() == T && sds[f]->cols() == D));
    if (!shape) throw std::invalid_argument("combine_forecasts: every forecast and sd must be T x D like the data");
  }
  const double lambda = options.discount;
  CombinedForecast out;
  out.mean = *forecasts[0];
  out.sd = *sds[0];
  out.weights = Eigen::MatrixXd::Zero(T, F);
  Eigen::VectorXd frame_error(F), errors = Eigen::VectorXd::Zero(F);
  bool measured = false;  // has any frame had an error to measure
  // Per forecaster and channel, the discounted squared error and count: the sd of those without one.
  Eigen::MatrixXd channel_error = Eigen::MatrixXd::Zero(F, D), channel_count = Eigen::MatrixXd::Zero(F, D);
  for (long t = std::max(first_row, 0); t < T; ++t) {
    const Eigen::VectorXd w = inverse_error_weights(errors, measured, options.exponent);
    out.weights.row(t) = w.transpose();
    for (long c = 0; c < D; ++c) {
      double total = 0.0, mean = 0.0;
      for (long f = 0; f < F; ++f) {
        if (!std::isfinite((*forecasts[f])(t, c))) continue;
        total += w(f);
        mean += w(f) * (*forecasts[f])(t, c);
      }
      if (total == 0.0) continue;  // no forecaster predicts it: the first one's (NaN) stays
      mean /= total;
      double variance = 0.0;
      for (long f = 0; f < F; ++f) {
        const double x = (*forecasts[f])(t, c);
        if (!std::isfinite(x)) continue;
        double sd = sds[f] ? (*sds[f])(t, c) : std::nan("");
        if (!sds[f] && channel_count(f, c) > 0.0) sd = std::sqrt(channel_error(f, c) / channel_count(f, c));
        if (!std::isfinite(sd)) sd = (*sds[0])(t, c);
        variance += w(f) / total * (sd * sd + (x - mean) * (x - mean));
      }
      out.mean(t, c) = mean;
      out.sd(t, c) = std::sqrt(variance);
    }
    // This frame's errors, for the frames after it.
    frame_error.setZero();
    long entries = 0;
    for (long c = 0; c < D; ++c) {
      if (std::isnan(data(t, c))) continue;
      bool all = true;
      for (long f = 0; f < F; ++f) all = all && std::isfinite((*forecasts[f])(t, c));
      for (long f = 0; f < F; ++f) {
        const double x = (*forecasts[f])(t, c);
        if (!std::isfinite(x)) continue;
        const double e2 = (data(t, c) - x) * (data(t, c) - x);
        channel_error(f, c) = lambda * channel_error(f, c) + e2;
        channel_count(f, c) = lambda * channel_count(f, c) + 1.0;
        if (all) frame_error(f) += e2;
      }
      if (all) ++entries;
    }
    if (entries == 0) continue;
    errors = lambda * errors + frame_error / static_cast<double>(entries);
    measured = true;
  }
  return out;
}

}  // namespace switchdyn
