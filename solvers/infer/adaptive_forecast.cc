#include "solvers/infer/adaptive_forecast.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "solvers/evaluate/gap_filling.h"
#include "solvers/train/initialize.h"

namespace switchdyn {
namespace {

// Discounted ridge regression of targets (rows) on features: y ~ C f.
class DiscountedRegression {
 public:
  DiscountedRegression(int features, int targets, double forgetting, double ridge)
      : gram_(Eigen::MatrixXd::Zero(features, features)),
        cross_(Eigen::MatrixXd::Zero(targets, features)),
        forgetting_(forgetting),
        ridge_(ridge) {}

  bool ready() const { return gram_.trace() > 0.0; }

  // The coefficients of the frames added so far (targets x features), shrunk towards `centre`
  // (targets x features; empty: 0).
  Eigen::MatrixXd coefficients(const Eigen::MatrixXd& centre = Eigen::MatrixXd()) const {
    const double penalty = ridge_ * gram_.trace() / static_cast<double>(gram_.rows());
    Eigen::MatrixXd a = gram_;
    a.diagonal().array() += penalty;
    Eigen::MatrixXd b = cross_;
    if (centre.size()) b += penalty * centre;
    return a.ldlt().solve(b.transpose()).transpose();
  }

  void discount() {
    gram_ *= forgetting_;
    cross_ *= forgetting_;
  }
  void add(const Eigen::VectorXd& features, const Eigen::VectorXd& targets) {
    gram_.noalias() += features * features.transpose();
    cross_.noalias() += targets * features.transpose();
  }

 private:
  Eigen::MatrixXd gram_, cross_;
  double forgetting_, ridge_;
};

// Causal fill: a missing entry holds its channel's last value; before the channel's first
// observation, the emission's offset (the training mean).
RowMatrix causal_fill(const RowMatrix& x, const Eigen::VectorXd& offset) {
  RowMatrix filled = fill_hold_last(x);
  for (long t = 0; t < filled.rows(); ++t) {
    for (long c = 0; c < filled.cols(); ++c) {
      if (std::isnan(filled(t, c))) filled(t, c) = offset(c);
    }
  }
  return filled;
}

}  // namespace

AdaptiveForecast adaptive_forecast(const GenerativeParams& params, const RowMatrix& x, int first_row,
                                   const AdaptiveForecastOptions& options) {
  const long frames = x.rows(), d = x.cols();
  const int k = params.config.latent_dim;
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  const RowMatrix filled = causal_fill(x, b);
  const RowMatrix m = project_onto_emission(params, filled).mean;
  const RowMatrix residual = filled - ((m * w.transpose()).rowwise() + b.transpose());
  AdaptiveForecast out{RowMatrix::Constant(frames, d, std::nan("")), RowMatrix::Constant(frames, d, params.obs_sd)};
  DiscountedRegression latent(2 * k, k, options.forgetting, options.ridge);
  DiscountedRegression carried(2, 1, options.forgetting, options.ridge);
  DiscountedRegression pooled(2, 1, options.forgetting, options.ridge);  // one AR(2) for every latent
  Eigen::VectorXd squared_error = Eigen::VectorXd::Zero(d), error_weight = Eigen::VectorXd::Zero(d);
  auto increment = [](const RowMatrix& v, long t) -> Eigen::RowVectorXd { return v.row(t) - v.row(t - 1); };
  for (long t = std::max<long>(first_row, 2); t < frames; ++t) {
    const bool regressed = t >= 3;  // frame t's increment has two before it
    Eigen::VectorXd features(2 * k);  // the latents' two increments before frame t's
    if (regressed) features << increment(m, t - 1).transpose(), increment(m, t - 2).transpose();
    Eigen::RowVectorXd dm = increment(m, t - 1), dr = increment(residual, t - 1);
    if (regressed && latent.ready()) {
      const Eigen::Vector2d shared = pooled.coefficients().row(0).transpose();
      Eigen::MatrixXd centre = Eigen::MatrixXd::Zero(k, 2 * k);
      centre.leftCols(k).diagonal().setConstant(shared(0));
      centre.rightCols(k).diagonal().setConstant(shared(1));
      dm = (latent.coefficients(centre) * features).transpose();
      const Eigen::Vector2d rho = carried.coefficients().row(0).transpose();
      dr = rho(0) * increment(residual, t - 1) + rho(1) * increment(residual, t - 2);
    }
    out.mean.row(t) = filled.row(t - 1) + dm * w.transpose() + dr;
    // Each channel's discounted mean squared error, shrunk towards the mean over the channels by
    // one frame's worth: a channel that has barely moved would otherwise claim an sd of ~0.
    const double pooled_mse = error_weight.sum() > 0.0 ? squared_error.sum() / error_weight.sum() : 0.0;
    for (long c = 0; c < d; ++c) {
      if (error_weight(c) > 0.0) out.sd(t, c) = std::sqrt((squared_error(c) + pooled_mse) / (error_weight(c) + 1.0));
      if (std::isnan(x(t, c))) continue;
      const double e = x(t, c) - out.mean(t, c);
      squared_error(c) = options.forgetting * squared_error(c) + e * e;
      error_weight(c) = options.forgetting * error_weight(c) + 1.0;
    }
    // Frame t's increments, regressed on the two before, for the frames after it.
    if (!regressed) continue;
    latent.discount();
    carried.discount();
    latent.add(features, increment(m, t).transpose());
    pooled.discount();
    for (int i = 0; i < k; ++i) {
      pooled.add(Eigen::Vector2d(features(i), features(k + i)), Eigen::VectorXd::Constant(1, m(t, i) - m(t - 1, i)));
    }
    for (long c = 0; c < d; ++c) {
      const bool observed = !std::isnan(x(t, c)) && !std::isnan(x(t - 1, c)) && !std::isnan(x(t - 2, c)) && !std::isnan(x(t - 3, c));
      if (!observed) continue;
      carried.add(Eigen::Vector2d(residual(t - 1, c) - residual(t - 2, c), residual(t - 2, c) - residual(t - 3, c)),
                  Eigen::VectorXd::Constant(1, residual(t, c) - residual(t - 1, c)));
    }
  }
  return out;
}

}  // namespace switchdyn
