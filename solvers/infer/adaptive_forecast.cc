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
    return coefficients_with_penalty(ridge_, centre);
  }
  // The same with `ridge` in place of the regression's own.
  Eigen::MatrixXd coefficients_with_penalty(double ridge, const Eigen::MatrixXd& centre = Eigen::MatrixXd()) const {
    const double penalty = ridge * gram_.trace() / static_cast<double>(gram_.rows());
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

// Each channel's discounted mean squared error of a forecaster, as its sd: shrunk towards the
// mean over the channels by one frame's worth, since a channel that has barely moved would
// otherwise claim an sd of ~0.
class ChannelErrorSd {
 public:
  ChannelErrorSd(long channels, double forgetting)
      : squared_error_(Eigen::VectorXd::Zero(channels)), weight_(Eigen::VectorXd::Zero(channels)), forgetting_(forgetting) {}

  // The sd of frame t's forecast (`fallback` where the channel has no error yet), then frame t's
  // errors, for the frames after it.
  void record(const RowMatrix& x, long t, const RowMatrix& mean, double fallback, RowMatrix* sd) {
    const double pooled = weight_.sum() > 0.0 ? squared_error_.sum() / weight_.sum() : 0.0;
    for (long c = 0; c < x.cols(); ++c) {
      (*sd)(t, c) = weight_(c) > 0.0 ? std::sqrt((squared_error_(c) + pooled) / (weight_(c) + 1.0)) : fallback;
      if (std::isnan(x(t, c))) continue;
      const double e = x(t, c) - mean(t, c);
      squared_error_(c) = forgetting_ * squared_error_(c) + e * e;
      weight_(c) = forgetting_ * weight_(c) + 1.0;
    }
  }

 private:
  Eigen::VectorXd squared_error_, weight_;
  double forgetting_;
};

bool observed_back(const RowMatrix& x, long t, long c, int frames) {
  for (int i = 0; i <= frames; ++i) {
    if (std::isnan(x(t - i, c))) return false;
  }
  return true;
}

// The member that adapts fast: the projection's increments on their two before (K x 2K
// coefficients, ridge towards one AR(2) shared by the latents) and the residual's (pooled).
AdaptiveForecast latent_increment_forecast(const GenerativeParams& params, const RowMatrix& x, const RowMatrix& filled,
                                           int first_row, const AdaptiveForecastOptions& options) {
  const long frames = x.rows(), d = x.cols();
  const int k = params.config.latent_dim;
  const Eigen::MatrixXd w = params.emission_matrix();
  const RowMatrix m = project_onto_emission(params, filled).mean;
  const RowMatrix residual = filled - ((m * w.transpose()).rowwise() + params.emission_bias().transpose());
  AdaptiveForecast out{RowMatrix::Constant(frames, d, std::nan("")), RowMatrix::Constant(frames, d, params.obs_sd)};
  DiscountedRegression latent(2 * k, k, options.forgetting, options.ridge);
  DiscountedRegression carried(2, 1, options.forgetting, options.ridge);
  DiscountedRegression pooled(2, 1, options.forgetting, options.ridge);  // one AR(2) for every latent
  ChannelErrorSd sd(d, options.forgetting);
  auto increment = [](const RowMatrix& v, long t) -> Eigen::RowVectorXd { return v.row(t) - v.row(t - 1); };
  for (long t = std::max<long>(first_row, 1); t < frames; ++t) {
    const bool regressed = t >= 3;  // frame t's increment has two before it
    Eigen::VectorXd features(2 * k);  // the latents' two increments before frame t's
    if (regressed) features << increment(m, t - 1).transpose(), increment(m, t - 2).transpose();
    Eigen::RowVectorXd dm = Eigen::RowVectorXd::Zero(k), dr = Eigen::RowVectorXd::Zero(d);
    if (t >= 2) {  // constant velocity until the regressions have a frame
      dm = increment(m, t - 1);
      dr = increment(residual, t - 1);
    }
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
    sd.record(x, t, out.mean, params.obs_sd, &out.sd);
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
      if (!observed_back(x, t, c, 3)) continue;
      carried.add(Eigen::Vector2d(residual(t - 1, c) - residual(t - 2, c), residual(t - 2, c) - residual(t - 3, c)),
                  Eigen::VectorXd::Constant(1, residual(t, c) - residual(t - 1, c)));
    }
  }
  return out;
}

// The stable member: x^_t = x_{t-1} + a1 dx_{t-1} + a2 dx_{t-2}, one AR(2) of every channel's
// increments over all the frames before t, with a prior of `prior_frames` frames' worth at
// a = 0 (no change). Where the increments are unpredictable (a random walk from frame to
// frame: the AMC recordings of docs/results.md) it stays near repeating the last frame, with
// the small correction the data support.
AdaptiveForecast pooled_increment_forecast(const RowMatrix& x, const RowMatrix& filled, int first_row, double prior_frames,
                                           double fallback_sd, double sd_forgetting) {
  const long frames = x.rows(), d = x.cols();
  AdaptiveForecast out{RowMatrix::Constant(frames, d, std::nan("")), RowMatrix::Constant(frames, d, fallback_sd)};
  DiscountedRegression regression(2, 1, 1.0, 0.0);
  ChannelErrorSd sd(d, sd_forgetting);
  double count = 0.0;  // frames regressed
  for (long t = std::max<long>(first_row, 1); t < frames; ++t) {
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
    if (regression.ready()) a = regression.coefficients_with_penalty(prior_frames / count).row(0).transpose();
    const Eigen::RowVectorXd d1 = t >= 2 ? Eigen::RowVectorXd(filled.row(t - 1) - filled.row(t - 2)) : Eigen::RowVectorXd::Zero(d);
    const Eigen::RowVectorXd d2 = t >= 3 ? Eigen::RowVectorXd(filled.row(t - 2) - filled.row(t - 3)) : Eigen::RowVectorXd::Zero(d);
    out.mean.row(t) = filled.row(t - 1) + a(0) * d1 + a(1) * d2;
    sd.record(x, t, out.mean, fallback_sd, &out.sd);
    if (t < 3) continue;
    count += 1.0;
    for (long c = 0; c < d; ++c) {
      if (observed_back(x, t, c, 3)) regression.add(Eigen::Vector2d(d1(c), d2(c)), Eigen::VectorXd::Constant(1, x(t, c) - x(t - 1, c)));
    }
  }
  return out;
}

// Dynamic model averaging (Raftery, Karny & Ettler 2010): each member's weight proportional to
// its Gaussian predictive likelihood of the frames before t, each frame's log-likelihood
// discounted by `forgetting` per frame; equal weights before any frame. Summed over every
// channel of a frame, the evidence soon singles out the member that describes the recording.
AdaptiveForecast average_by_evidence(const AdaptiveForecast& a, const AdaptiveForecast& b, const RowMatrix& x,
                                     int first_row, double forgetting) {
  AdaptiveForecast out = a;
  Eigen::Vector2d log_evidence = Eigen::Vector2d::Zero();
  for (long t = std::max(first_row, 1); t < x.rows(); ++t) {
    Eigen::Vector2d w = (log_evidence.array() - log_evidence.maxCoeff()).exp();
    w /= w.sum();
    Eigen::Vector2d frame_log = Eigen::Vector2d::Zero();
    for (long c = 0; c < x.cols(); ++c) {
      const double m0 = a.mean(t, c), m1 = b.mean(t, c);
      const double mean = w(0) * m0 + w(1) * m1;
      const double s0 = a.sd(t, c), s1 = b.sd(t, c);
      out.mean(t, c) = mean;
      out.sd(t, c) = std::sqrt(w(0) * (s0 * s0 + (m0 - mean) * (m0 - mean)) + w(1) * (s1 * s1 + (m1 - mean) * (m1 - mean)));
      // An entry either member claims to know exactly (sd 0: a channel that has not moved) is no
      // evidence between them.
      if (std::isnan(x(t, c)) || !(s0 > 0.0) || !(s1 > 0.0)) continue;
      const double z0 = (x(t, c) - m0) / s0, z1 = (x(t, c) - m1) / s1;
      frame_log(0) += -0.5 * z0 * z0 - std::log(s0);
      frame_log(1) += -0.5 * z1 * z1 - std::log(s1);
    }
    log_evidence = forgetting * log_evidence + frame_log;
  }
  return out;
}

}  // namespace

AdaptiveForecast adaptive_forecast(const GenerativeParams& params, const RowMatrix& x, int first_row,
                                   const AdaptiveForecastOptions& options) {
  const RowMatrix filled = causal_fill(x, params.emission_bias());
  const AdaptiveForecast fast = latent_increment_forecast(params, x, filled, first_row, options);
  const AdaptiveForecast stable =
      pooled_increment_forecast(x, filled, first_row, options.prior_frames, params.obs_sd, options.forgetting);
  return average_by_evidence(fast, stable, x, first_row, options.forgetting);
}

}  // namespace switchdyn
