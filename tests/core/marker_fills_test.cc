// The marker-based gap fills: PCA regression on the other markers and the rigid-body fill.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>

#include "solvers/evaluate/gap_filling.h"
#include "solvers/evaluate/marker_fills.h"

namespace switchdyn {
namespace {

// A rigid cluster of `markers` markers turning about the vertical axis and drifting, with
// noise of sd `noise`; one x/y/z triplet per marker.
RowMatrix turning_body(int frames, int markers, double noise, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Matrix3Xd shape(3, markers);
  for (int m = 0; m < markers; ++m) shape.col(m) << gauss(random), gauss(random), gauss(random);
  RowMatrix data(frames, 3 * markers);
  for (int t = 0; t < frames; ++t) {
    const double angle = 0.05 * t + 0.5 * std::sin(0.1 * t);
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d place(0.02 * t, std::sin(0.03 * t), 0.0);
    for (int m = 0; m < markers; ++m) {
      const Eigen::Vector3d p = turn * shape.col(m) + place;
      for (int c = 0; c < 3; ++c) data(t, 3 * m + c) = p(c) + noise * gauss(random);
    }
  }
  return data;
}

double gap_rmse(const RowMatrix& truth, const RowMatrix& filled, long marker, long first, long last) {
  double sum = 0;
  for (long t = first; t <= last; ++t) sum += (filled.row(t).segment<3>(3 * marker) - truth.row(t).segment<3>(3 * marker)).squaredNorm();
  return std::sqrt(sum / (3.0 * static_cast<double>(last - first + 1)));
}

TEST(MarkerFills, GapsAreRunsOfFramesWithAnyChannelMissing) {
  RowMatrix data = RowMatrix::Zero(10, 6);
  data(2, 1) = data(3, 0) = data(9, 4) = std::nan("");
  const std::vector<MarkerGap> gaps = marker_gaps(data, 3);
  ASSERT_EQ(gaps.size(), 2u);
  EXPECT_EQ(gaps[0].marker, 0);
  EXPECT_EQ(gaps[0].first, 2);
  EXPECT_EQ(gaps[0].last, 3);
  EXPECT_EQ(gaps[1].marker, 1);
  EXPECT_EQ(gaps[1].length(), 1);
}

TEST(MarkerFills, RigidBodyFillFollowsATurningBodyThatSplinesCannot) {
  const RowMatrix truth = turning_body(200, 6, 0.0, 1);
  RowMatrix gappy = truth;
  gappy.block(60, 0, 40, 3).setConstant(std::nan(""));  // marker 0, 40 frames
  const RowMatrix rigid = fill_rigid_body(gappy);
  const double rigid_error = gap_rmse(truth, rigid, 0, 60, 99);
  EXPECT_LT(rigid_error, 1e-9);  // exact for a noiseless rigid body
  EXPECT_GT(gap_rmse(truth, fill_cubic_spline(gappy), 0, 60, 99), 0.05);
  EXPECT_EQ(rigid.row(10), truth.row(10));  // observed frames untouched
}

TEST(MarkerFills, RigidBodyFillWithOneDonorCarriesItsTranslation) {
  RowMatrix truth(30, 6);
  for (int t = 0; t < 30; ++t) truth.row(t) << t, 0, 0, t + 1.0, 2.0, 0;
  RowMatrix gappy = truth;
  gappy.block(10, 0, 5, 3).setConstant(std::nan(""));
  EXPECT_LT(gap_rmse(truth, fill_rigid_body(gappy), 0, 10, 14), 1e-12);
}

TEST(MarkerFills, PcaRegressionRecoversALowRankLinearPattern) {
  // Markers that are linear mixtures of three sources: what the regression can learn exactly.
  constexpr int kFrames = 300, kMarkers = 8;
  std::mt19937_64 random(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd mixing(3, 3 * kMarkers);
  for (long i = 0; i < mixing.size(); ++i) mixing(i) = gauss(random);
  RowMatrix truth(kFrames, 3 * kMarkers);
  for (int t = 0; t < kFrames; ++t) {
    const Eigen::RowVector3d sources(std::sin(0.07 * t), std::cos(0.13 * t), std::sin(0.031 * t + 1));
    truth.row(t) = sources * mixing;
    for (long c = 0; c < truth.cols(); ++c) truth(t, c) += 0.001 * gauss(random);
  }
  RowMatrix gappy = truth;
  gappy.block(100, 6, 50, 3).setConstant(std::nan(""));  // marker 2
  gappy.block(200, 0, 30, 3).setConstant(std::nan(""));  // marker 0
  const RowMatrix pca = fill_pca_regression(gappy, 3);
  EXPECT_LT(gap_rmse(truth, pca, 2, 100, 149), 0.01);
  EXPECT_LT(gap_rmse(truth, pca, 0, 200, 229), 0.01);
  EXPECT_GT(gap_rmse(truth, fill_cubic_spline(gappy), 2, 100, 149), 0.1);
}

TEST(MarkerFills, NothingToGoOnLeavesTheGapMissing) {
  RowMatrix data = RowMatrix::Zero(20, 6);
  data.block(5, 0, 5, 6).setConstant(std::nan(""));  // both markers missing together
  const RowMatrix pca = fill_pca_regression(data, 3), rigid = fill_rigid_body(data);
  EXPECT_TRUE(std::isnan(pca(6, 0)));
  EXPECT_TRUE(std::isnan(rigid(6, 0)));
}

// A body of 12 markers with marker 0 to fill, every other marker's position noisy (sd 0.05,
// markers 6-11 sd 0.15): the labs' three equally weighted donors carry their noise into the gap,
// every donor weighted by rigidity averages it out over the tight ones. (On 85_02 and HDM05 the
// weighted fill has a fifth to a quarter of the 3-donor fill's error, docs/results.md.)
TEST(MarkerFills, RigidityWeightedDonorsBeatThreeEquallyWeightedOnes) {
  const RowMatrix truth = turning_body(300, 12, 0.0, 4);
  std::mt19937_64 random(9);
  std::normal_distribution<double> gauss(0.0, 1.0);
  RowMatrix noisy = truth;
  for (long t = 0; t < noisy.rows(); ++t) {
    for (long c = 3; c < noisy.cols(); ++c) noisy(t, c) += (c < 18 ? 0.05 : 0.15) * gauss(random);
  }
  RowMatrix gappy = noisy;
  gappy.block(100, 0, 60, 3).setConstant(std::nan(""));
  const double equal = gap_rmse(truth, fill_rigid_body(gappy), 0, 100, 159);
  const double weighted = gap_rmse(truth, fill_rigid_body(gappy, rigidity_weighted_donors()), 0, 100, 159);
  // Measured: equal weights 0.047, weighted 0.035.
  EXPECT_LT(weighted, 0.85 * equal);
  RigidBodyOptions bad;
  bad.rigidity_power = -1;
  EXPECT_THROW(fill_rigid_body(gappy, bad), std::invalid_argument);
  bad = RigidBodyOptions();
  bad.donors = 0;
  EXPECT_THROW(fill_rigid_body(gappy, bad), std::invalid_argument);
}

// A fill pushed off the rigid body is pulled back towards the marker's distances to its
// neighbours; its sd narrows; observed entries and a fill with nothing to go on stay as they are.
TEST(MarkerFills, DistanceConstraintsPullAFillBackOntoTheBody) {
  const RowMatrix truth = turning_body(200, 8, 0.001, 6);
  RowMatrix gappy = truth;
  gappy.block(50, 0, 40, 3).setConstant(std::nan(""));
  RowMatrix filled = truth, sd = RowMatrix::Zero(truth.rows(), truth.cols());
  for (long t = 50; t < 90; ++t) {
    filled.row(t).segment<3>(0) += Eigen::RowVector3d(0.3, -0.2, 0.25);  // off by 0.26 per channel
    sd.row(t).segment<3>(0).setConstant(0.3);
  }
  const ConstrainedFill constrained = constrain_marker_distances(gappy, filled, sd);
  const double before = gap_rmse(truth, filled, 0, 50, 89), after = gap_rmse(truth, constrained.mean, 0, 50, 89);
  // Measured: 0.253 before, 0.0012 after (sd 0.0026).
  EXPECT_LT(after, 0.05 * before);
  EXPECT_LT(constrained.sd(60, 0), 0.3);
  EXPECT_GT(constrained.sd(60, 0), 0.0);
  EXPECT_EQ(constrained.mean.row(10), truth.row(10));
  EXPECT_EQ(constrained.sd(10, 0), 0.0);
  for (long c = 3; c < truth.cols(); ++c) EXPECT_EQ(constrained.mean(60, c), truth(60, c));
  // A NaN fill stays NaN.
  RowMatrix unfilled = filled;
  unfilled.row(70).segment<3>(0).setConstant(std::nan(""));
  EXPECT_TRUE(std::isnan(constrain_marker_distances(gappy, unfilled, sd).mean(70, 0)));
  EXPECT_THROW(constrain_marker_distances(gappy, filled.leftCols(6), sd), std::invalid_argument);
  EXPECT_THROW(constrain_marker_distances(gappy.leftCols(4), filled.leftCols(4), sd.leftCols(4)), std::invalid_argument);
}

}  // namespace
}  // namespace switchdyn
