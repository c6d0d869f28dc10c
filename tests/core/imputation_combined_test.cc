// The combined imputer: weights of candidate fills learnt on gaps hidden in the recording itself,
// by gap length, and on the rolling recording (real gaps, 17.5 fps) ahead of the model's residual
// spline and of the field's baselines.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "datasets/hide.h"
#include "datasets/motion_file.h"
#include "solvers/evaluate/fill_combination.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/evaluate/marker_fills.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/infer/apply_model.h"
#include "solvers/train/fit.h"

namespace switchdyn {
namespace {

TEST(FillCombination, RunLengthsAndBridgeVariance) {
  RowMatrix data = RowMatrix::Zero(8, 1);
  data(2, 0) = data(3, 0) = data(4, 0) = data(7, 0) = std::nan("");
  const RowMatrix lengths = missing_run_lengths(data), bridge = bridge_variance(data);
  EXPECT_EQ(lengths(3, 0), 3);
  EXPECT_EQ(lengths(7, 0), 1);
  EXPECT_EQ(lengths(0, 0), 0);
  EXPECT_DOUBLE_EQ(bridge(2, 0), 1.0 * 3.0 / 4.0);  // 1 frame after the left edge, 3 before the right
  EXPECT_DOUBLE_EQ(bridge(3, 0), 1.0);
  EXPECT_DOUBLE_EQ(bridge(7, 0), 1.0);  // one-sided: the distance from the last observation
  EXPECT_EQ(bridge(1, 0), 0);
  // 3 frames at 10 fps are 0.3 s and 1 frame 0.1 s: both in the first bin, none in the second.
  RowMatrix truth = RowMatrix::Constant(8, 1, 5.0);
  EXPECT_EQ(truth_in_gap_bin(truth, data, 10.0, kGapLengthBins[0]).array().isNaN().count(), 4);
  EXPECT_EQ(truth_in_gap_bin(truth, data, 10.0, kGapLengthBins[1]).array().isNaN().count(), 8);
}

// Candidate A is exact on short gaps and poor on long ones, B the other way round: the weights,
// fitted per gap length, pick each where it is right.
TEST(FillCombination, WeightsFollowEachCandidateWhereItIsRight) {
  constexpr long kFrames = 400;
  std::mt19937_64 random(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  RowMatrix truth_all(kFrames, 2);
  for (long t = 0; t < kFrames; ++t) truth_all.row(t) << std::sin(0.05 * t), std::cos(0.03 * t);
  RowMatrix gappy = truth_all;
  for (long start = 5; start + 30 < kFrames; start += 40) {
    const long length = (start / 40) % 2 ? 4 : 25;  // short and long gaps by turns
    gappy.block(start, (start / 40) % 3 == 0 ? 0 : 1, length, 1).setConstant(std::nan(""));
  }
  const RowMatrix truth = gappy.array().isNaN().select(truth_all, RowMatrix::Constant(kFrames, 2, std::nan("")));
  const RowMatrix lengths = missing_run_lengths(gappy);
  RowMatrix a = gappy, b = gappy;
  for (long t = 0; t < kFrames; ++t) {
    for (long c = 0; c < 2; ++c) {
      if (!std::isnan(gappy(t, c))) continue;
      const bool short_gap = lengths(t, c) < 10;
      a(t, c) = truth_all(t, c) + (short_gap ? 0.0 : 0.5 * gauss(random));
      b(t, c) = truth_all(t, c) + (short_gap ? 0.5 * gauss(random) : 0.0);
    }
  }
  const FillWeights w = fit_fill_weights(truth, gappy, {a, b}, {10.0}, /*min_entries=*/10);
  ASSERT_EQ(w.weights.size(), 2u);
  EXPECT_GT(w.weights[0](0), 0.99);  // short gaps: A
  EXPECT_GT(w.weights[1](1), 0.99);  // long gaps: B
  EXPECT_NEAR(w.weights[0].sum(), 1.0, 1e-12);
  const CombinedFill combined = combine_fills(gappy, {a, b}, w);
  EXPECT_LT(error_sums(truth, combined.mean).rmse(), 0.01);
  EXPECT_EQ(combined.mean(0, 0), gappy(0, 0));  // observed entries as they are
  EXPECT_EQ(combined.sd(0, 0), 0.0);
  // A candidate with no value at an entry leaves it to the others.
  RowMatrix b_gappy = b;
  b_gappy(5, 0) = std::nan("");
  const CombinedFill partial = combine_fills(gappy, {a, b_gappy}, w);
  EXPECT_EQ(partial.mean(5, 0), a(5, 0));
}

// A candidate with no value on most validation entries (PCA regression with no other marker)
// takes no weight instead of keeping the others from being fitted; no validation entry at all
// leaves the weight on the first candidate.
TEST(FillCombination, ACandidateMostlyWithoutValuesTakesNoWeight) {
  RowMatrix gappy = RowMatrix::Zero(100, 1);
  for (long t = 0; t < 100; ++t) gappy(t, 0) = 0.1 * t;
  RowMatrix truth = RowMatrix::Constant(100, 1, std::nan(""));
  for (long t = 20; t < 80; t += 3) truth(t, 0) = gappy(t, 0), gappy(t, 0) = std::nan("");
  RowMatrix exact = gappy, noisy = gappy, empty = gappy;
  for (long t = 20; t < 80; t += 3) exact(t, 0) = truth(t, 0), noisy(t, 0) = truth(t, 0) + (t % 2 ? 1.0 : -1.0);
  const FillWeights w = fit_fill_weights(truth, gappy, {noisy, empty, exact}, {}, /*min_entries=*/5);
  EXPECT_EQ(w.validation_entries, 20);
  EXPECT_EQ(w.weights[0](1), 0.0);
  EXPECT_GT(w.weights[0](2), 0.99);
  const FillWeights none = fit_fill_weights(RowMatrix::Constant(100, 1, std::nan("")), gappy, {noisy, exact}, {});
  EXPECT_EQ(none.validation_entries, 0);
  EXPECT_EQ(none.weights[0](0), 1.0);
}

// The weights minimise the absolute error: candidate A is exact but for a few gross failures
// (a rigid-body fill whose donors turned with another segment), B off by 1 everywhere. Squared
// error would hedge with B (least squares puts two thirds of the weight on it); absolute error
// leaves the weight on A. A candidate more than twice
// the best one's mean absolute error (C) takes none.
TEST(FillCombination, WeightsAreRobustToAFewGrossFailuresAndDropClearlyWorseFills) {
  constexpr long kFrames = 600;
  RowMatrix truth_all(kFrames, 1);
  for (long t = 0; t < kFrames; ++t) truth_all(t, 0) = std::sin(0.02 * t);
  RowMatrix gappy = truth_all;
  for (long start = 10; start + 10 < kFrames; start += 20) gappy.block(start, 0, 5, 1).setConstant(std::nan(""));
  const RowMatrix truth = gappy.array().isNaN().select(truth_all, RowMatrix::Constant(kFrames, 1, std::nan("")));
  RowMatrix a = gappy, b = gappy, c = gappy;
  long entry = 0;
  for (long t = 0; t < kFrames; ++t) {
    if (!std::isnan(gappy(t, 0))) continue;
    a(t, 0) = truth_all(t, 0) + (entry % 50 == 0 ? 10.0 : 0.0);  // 2% gross failures
    b(t, 0) = truth_all(t, 0) + (entry % 2 ? 1.0 : -1.0);
    c(t, 0) = truth_all(t, 0) + 4.0 * (entry % 2 ? 1.0 : -1.0);
    ++entry;
  }
  const FillWeights w = fit_fill_weights(truth, gappy, {a, b, c}, {}, /*min_entries=*/10);
  EXPECT_GT(w.weights[0](0), 0.95);
  EXPECT_EQ(w.weights[0](2), 0.0);
  RowMatrix wrong_shape = a.topRows(10);
  EXPECT_THROW(fit_fill_weights(truth, gappy, {a, wrong_shape}, {}), std::invalid_argument);
}

const std::string kRolling = std::string(SWITCHDYN_SHARED_DATASETS) + "/c3d/03_rolling.c3d";

// The rolling recording at 17.5 fps with its 22.9% real gaps, a further 10% hidden in gaps of
// 0.1-1 s (hiding seed 2), S = 2, K = 8 fitted to the gappy data (docs/results.md measures
// seeds 0-9).
TEST(CombinedImputer, RollingRecordingBeatsTheResidualSplineAndTheBaselines) {
  if (!std::filesystem::exists(kRolling)) GTEST_SKIP() << "reference data not found at " << kRolling;
  LoadOptions load;
  load.preprocess.fps = 17.5;
  const Sequence rolling = load_motion_file(kRolling, load);
  ASSERT_EQ(rolling.num_frames(), 231);
  HideOptions h;
  h.fraction = 0.1;
  h.seed = 2;
  h.min_length = 1;
  h.max_length = 17;
  const HiddenSequence hidden = hide_entries(rolling, h);
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 8;
  FitOptions options;
  options.seed = 2;
  const FitResult fit = fit_model({hidden.sequence}, config, options);
  const Imputation combined = impute_combined(fit.model, hidden.sequence, fit.posteriors.front(), InferOptions());
  const RowMatrix truth = hidden.mask.select(rolling.values, RowMatrix::Constant(rolling.values.rows(), rolling.values.cols(), std::nan("")));
  const RowMatrix& gappy = hidden.sequence.values;
  const double error = error_sums(truth, combined.mean).rmse();
  const double residual_spline = error_sums(truth, fill_with_residual_spline(gappy, combined.recon_mean)).rmse();
  // Measured: combined 10.8 mm, residual spline 31.9, rigid body over every marker weighted by
  // rigidity (a candidate) 22.5, the labs' 3-donor rigid body 40.8, cubic spline 44.3, PCA
  // regression 83.1.
  EXPECT_LT(error, 13.0);
  EXPECT_LT(error, 0.5 * residual_spline);
  EXPECT_LT(error, 0.6 * error_sums(truth, fill_cubic_spline(fill_rigid_body(gappy, rigidity_weighted_donors()))).rmse());
  EXPECT_LT(error, 0.35 * error_sums(truth, fill_cubic_spline(fill_rigid_body(gappy))).rmse());
  EXPECT_LT(error, 0.35 * error_sums(truth, fill_cubic_spline(gappy)).rmse());
  EXPECT_LT(error, 0.35 * error_sums(truth, fill_cubic_spline(fill_pca_regression(gappy, 3))).rmse());
  // The sd: measured 95.2% of the hidden entries within +-1.96 sd.
  const CalibrationSums calibration = calibration_sums(truth, combined.mean, combined.sd, 0);
  EXPECT_GT(calibration.coverage_95(), 0.85);
  EXPECT_LT(calibration.coverage_95(), 0.99);
  for (long t = 0; t < gappy.rows(); ++t) {
    for (long c = 0; c < gappy.cols(); ++c) {
      if (!std::isnan(gappy(t, c))) ASSERT_EQ(combined.mean(t, c), gappy(t, c));
      else ASSERT_TRUE(std::isfinite(combined.mean(t, c)));
    }
  }
}

const std::string k8502 = std::string(SWITCHDYN_SHARED_DATASETS) + "/c3d/85_02.c3d";

// CMU 85_02 (41 complete markers, 30 fps, 203 frames), 10% hidden in gaps of 0.1-1 s (hiding
// seed 0, the experiment's protocol): a short recording of a walking subject, where the model's
// own fills are far off and the rigid-body fill carries the gaps. The combined imputer beats the
// labs' 3-donor rigid-body fill overall and in every gap-length bin (docs/results.md: seeds 0-9).
TEST(CombinedImputer, WalkingMarkersBeatTheLabsRigidBodyFillInEveryGapLength) {
  if (!std::filesystem::exists(k8502)) GTEST_SKIP() << "reference data not found at " << k8502;
  const Sequence walk = load_motion_file(k8502, LoadOptions());
  ASSERT_EQ(walk.frame_rate, 30.0);
  HideOptions h;
  h.fraction = 0.1;
  h.seed = 0;
  h.min_length = 3;
  h.max_length = 30;
  const HiddenSequence hidden = hide_entries(walk, h);
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 8;
  FitOptions options;
  options.seed = 0;
  const FitResult fit = fit_model({hidden.sequence}, config, options);
  const Imputation combined = impute_combined(fit.model, hidden.sequence, fit.posteriors.front(), InferOptions());
  const RowMatrix truth = hidden.mask.select(walk.values, RowMatrix::Constant(walk.values.rows(), walk.values.cols(), std::nan("")));
  const RowMatrix& gappy = hidden.sequence.values;
  const RowMatrix rigid = fill_cubic_spline(fill_rigid_body(gappy));
  const double error = error_sums(truth, combined.mean).rmse();
  // Measured: combined 8.5 mm, rigid body 11.6, PCA regression 116, cubic spline 181; by bin
  // (0.1-0.5 / 0.5-1 / 1-2 s) combined 4.6 / 9.3 / 9.8 against the rigid body's 7.6 / 12.1 / 16.1.
  EXPECT_LT(error, 10.0);
  EXPECT_LT(error, 0.85 * error_sums(truth, rigid).rmse());
  EXPECT_LT(error, 0.1 * error_sums(truth, fill_cubic_spline(fill_pca_regression(gappy, 3))).rmse());
  EXPECT_LT(error, 0.1 * error_sums(truth, fill_cubic_spline(gappy)).rmse());
  int bins = 0;
  for (const GapLengthBin& bin : kGapLengthBins) {
    const RowMatrix in_bin = truth_in_gap_bin(truth, gappy, walk.frame_rate, bin);
    if (error_sums(in_bin, rigid).count == 0) continue;
    ++bins;
    EXPECT_LT(error_sums(in_bin, combined.mean).rmse(), 0.9 * error_sums(in_bin, rigid).rmse()) << bin.label();
  }
  EXPECT_EQ(bins, 3);
}

}  // namespace
}  // namespace switchdyn
