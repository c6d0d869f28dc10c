// The forecast whose dynamics are learnt online on the sequence itself
// (solvers/infer/adaptive_forecast.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "solvers/evaluate/metrics.h"
#include "solvers/infer/adaptive_forecast.h"

namespace switchdyn {
namespace {

constexpr int kChannels = 6, kLatent = 2;

// An emission of two orthonormal directions in six channels, offset 0.
GenerativeParams two_direction_emission() {
  ModelConfig config;
  config.latent_dim = kLatent;
  GenerativeParams params = GenerativeParams::zeros(config, kChannels);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(kChannels, kLatent);
  w.col(0) << 1, 1, 1, 0, 0, 0;
  w.col(1) << 0, 0, 0, 1, -1, 1;
  w /= std::sqrt(3.0);
  params.set_emission(w, Eigen::VectorXd::Zero(kChannels));
  params.obs_sd = 0.01;
  return params;
}

// A slowly decaying rotation in the emission's plane, z_t = 0.99 R(0.4) z_{t-1}: dynamics no
// fit has seen, which the latents' increments follow exactly (dz_t = M dz_{t-1}). Plus small
// noise on every channel.
RowMatrix rotating_motion(const GenerativeParams& params, int frames, double noise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, noise);
  const double c = std::cos(0.4), s = std::sin(0.4);
  Eigen::Matrix2d m;
  m << c, -s, s, c;
  m *= 0.99;
  Eigen::Vector2d z(2.0, 0.0);
  RowMatrix x(frames, kChannels);
  for (int t = 0; t < frames; ++t) {
    x.row(t) = (params.emission_matrix() * z).transpose();
    for (int i = 0; i < kChannels; ++i) x(t, i) += gauss(rng);
    z = m * z;
  }
  return x;
}

RowMatrix constant_velocity(const RowMatrix& x) {
  RowMatrix out = RowMatrix::Constant(x.rows(), x.cols(), std::nan(""));
  for (long t = 2; t < x.rows(); ++t) out.row(t) = 2.0 * x.row(t - 1) - x.row(t - 2);
  return out;
}

RowMatrix persistence(const RowMatrix& x) {
  RowMatrix out = RowMatrix::Constant(x.rows(), x.cols(), std::nan(""));
  for (long t = 1; t < x.rows(); ++t) out.row(t) = x.row(t - 1);
  return out;
}

TEST(AdaptiveForecast, LearnsLatentDynamicsTheFitNeverSaw) {
  const GenerativeParams params = two_direction_emission();
  const RowMatrix x = rotating_motion(params, 300, 0.0005);
  const AdaptiveForecast f = adaptive_forecast(params, x, 2);
  // From frame 50 on (the regression has seen about 20 frames' worth by then). Measured:
  // adaptive 0.0011, constant velocity 0.035, persistence 0.088 (rms, data units); sd 0.00097.
  const double adaptive = error_sums(x, f.mean, 50).rmse();
  EXPECT_LT(adaptive, 0.3 * error_sums(x, constant_velocity(x), 50).rmse());
  EXPECT_LT(adaptive, 0.1 * error_sums(x, persistence(x), 50).rmse());
  // Its sd is its own recent error: the same order as the error.
  const double sd = f.sd.bottomRows(100).mean();
  EXPECT_GT(sd, 0.3 * adaptive);
  EXPECT_LT(sd, 3.0 * adaptive);
}

// What the emission cannot represent (a channel moving outside its two directions) is carried
// with its own learnt dynamics, not held.
TEST(AdaptiveForecast, LearnsTheDynamicsOfWhatTheEmissionLeaves) {
  const GenerativeParams params = two_direction_emission();
  RowMatrix x = rotating_motion(params, 300, 0.0);
  Eigen::VectorXd outside(kChannels);
  outside << 1, -1, 0, 0, 0, 0;  // orthogonal to both directions
  for (int t = 0; t < x.rows(); ++t) x.row(t) += std::sin(0.1 * t) * outside.transpose();
  const AdaptiveForecast f = adaptive_forecast(params, x, 2);
  const double adaptive = error_sums(x, f.mean, 50).rmse();
  // Measured: 0.0055 against persistence's 0.097.
  EXPECT_LT(adaptive, 0.2 * error_sums(x, persistence(x), 50).rmse());
}

// Before any increment is regressed the fast member is constant velocity and the stable one
// repeats the last frame; frame 1 has no velocity, and frame 2 no evidence to weigh them by.
TEST(AdaptiveForecast, StartsBetweenPersistenceAndConstantVelocity) {
  const GenerativeParams params = two_direction_emission();
  const RowMatrix x = rotating_motion(params, 20, 0.01);
  const AdaptiveForecast f = adaptive_forecast(params, x, 1);
  EXPECT_TRUE(f.mean.topRows(1).array().isNaN().all());
  const RowMatrix cv = constant_velocity(x), hold = persistence(x);
  for (int c = 0; c < kChannels; ++c) {
    EXPECT_NEAR(f.mean(1, c), x(0, c), 1e-12);
    EXPECT_NEAR(f.mean(2, c), 0.5 * (cv(2, c) + hold(2, c)), 1e-12);
  }
  // Frame 3: weighted by frame 2's evidence, still between the two.
  for (int c = 0; c < kChannels; ++c) {
    EXPECT_GE(f.mean(3, c), std::min(cv(3, c), hold(3, c)) - 1e-12);
    EXPECT_LE(f.mean(3, c), std::max(cv(3, c), hold(3, c)) + 1e-12);
  }
  EXPECT_GT((f.mean.row(6) - cv.row(6)).norm(), 1e-6);  // learnt by then
  EXPECT_GT((f.mean.row(6) - hold.row(6)).norm(), 1e-6);
}

// Where the increments are a random walk, nothing learnt from a few frames helps; the stable
// member's evidence then outweighs the fast one's and the forecast stays close to persistence.
TEST(AdaptiveForecast, StaysNearPersistenceOnARandomWalk) {
  const GenerativeParams params = two_direction_emission();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 0.01);
  RowMatrix x(150, kChannels);
  x.row(0).setZero();
  for (int t = 1; t < x.rows(); ++t) {
    for (int c = 0; c < kChannels; ++c) x(t, c) = x(t - 1, c) + gauss(rng);
  }
  const AdaptiveForecast f = adaptive_forecast(params, x, 1);
  const double adaptive = error_sums(x, f.mean, 2).rmse(), hold = error_sums(x, persistence(x), 2).rmse();
  // Measured: 1.003 times persistence's error; constant velocity 1.42 times.
  EXPECT_LT(adaptive, 1.03 * hold);
  EXPECT_LT(adaptive, 0.8 * error_sums(x, constant_velocity(x), 2).rmse());
}

TEST(AdaptiveForecast, UsesNothingFromTheFrameItPredicts) {
  const GenerativeParams params = two_direction_emission();
  const RowMatrix x = rotating_motion(params, 80, 0.01);
  RowMatrix changed = x;
  changed.bottomRows(40).array() += 5.0;  // frames 40 on
  const AdaptiveForecast a = adaptive_forecast(params, x, 2), b = adaptive_forecast(params, changed, 2);
  EXPECT_TRUE(a.mean.middleRows(2, 39).isApprox(b.mean.middleRows(2, 39)));  // rows 2..40
  EXPECT_FALSE(a.mean.row(41).isApprox(b.mean.row(41)));
}

// Missing entries hold their last value (before their first: the emission's offset), so every
// frame from the first predicted one has a finite forecast, and a gap costs little.
TEST(AdaptiveForecast, MissingEntriesAreHeldNotPropagated) {
  const GenerativeParams params = two_direction_emission();
  const RowMatrix x = rotating_motion(params, 200, 0.0005);
  RowMatrix gappy = x;
  gappy.block(0, 0, 10, 1).setConstant(std::nan(""));    // channel 0 unseen at first
  gappy.block(100, 4, 15, 1).setConstant(std::nan(""));  // a gap of 15 frames
  const AdaptiveForecast f = adaptive_forecast(params, gappy, 2);
  EXPECT_TRUE(f.mean.bottomRows(198).array().isFinite().all());
  EXPECT_TRUE(f.sd.bottomRows(198).array().isFinite().all());
  // On the observed entries after the gap: measured 0.0015 against constant velocity's 0.026.
  EXPECT_LT(error_sums(gappy, f.mean, 130).rmse(), 0.3 * error_sums(x, constant_velocity(x), 130).rmse());
}

// A recording that does not move (a subject standing still, a channel held by the tracker):
// every forecast repeats it, with no 0/0 from the members' zero errors.
TEST(AdaptiveForecast, AStillRecordingIsRepeated) {
  const GenerativeParams params = two_direction_emission();
  RowMatrix x = RowMatrix::Constant(30, kChannels, 0.25);
  const AdaptiveForecast f = adaptive_forecast(params, x, 1);
  for (long t = 1; t < x.rows(); ++t) {
    for (int c = 0; c < kChannels; ++c) EXPECT_DOUBLE_EQ(f.mean(t, c), 0.25) << "frame " << t;
  }
  EXPECT_TRUE(f.sd.bottomRows(29).array().isFinite().all());
}

}  // namespace
}  // namespace switchdyn
