#include <gtest/gtest.h>

#include <cmath>

#include "datasets/asf_amc.h"
#include "datasets/bvh.h"
#include "datasets/c3d.h"
#include "datasets/preprocess.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;
using testing_util::shared_path;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Sequence table(const RowMatrix& values, double rate) {
  Sequence s;
  s.name = "t";
  s.source = "t.csv";
  s.values = values;
  s.frame_rate = rate;
  for (long c = 0; c < values.cols(); ++c) s.columns.push_back("c" + std::to_string(c));
  return s;
}

TEST(Preprocess, DefaultRateIsTheLargestWholeDecimationToAtMost30) {
  const PreprocessOptions defaults;
  EXPECT_DOUBLE_EQ(plan_resampling(120, defaults).step, 4);
  EXPECT_DOUBLE_EQ(plan_resampling(120, defaults).rate, 30);
  EXPECT_DOUBLE_EQ(plan_resampling(175, defaults).step, 6);
  EXPECT_NEAR(plan_resampling(175, defaults).rate, 29.1667, 1e-4);
  EXPECT_DOUBLE_EQ(plan_resampling(30, defaults).step, 1);
  EXPECT_DOUBLE_EQ(plan_resampling(0, defaults).step, 1);  // unknown rate: every frame
  PreprocessOptions o;
  o.fps = 120;
  EXPECT_DOUBLE_EQ(plan_resampling(120, o).step, 1);  // the file's own rate keeps every frame
  o.fps = 60;
  EXPECT_DOUBLE_EQ(plan_resampling(120, o).step, 2);
  o.fps = -1;
  EXPECT_DOUBLE_EQ(plan_resampling(120, o).step, 1);
  o.fps = 240;
  expect_input_error([&] { plan_resampling(120, o); }, {"fps", "at most"});
}

TEST(Preprocess, DecimationFrameCountsOnRealFiles) {
  SKIP_WITHOUT_SHARED("c3d/03_rolling.c3d");
  C3dInfo info;
  const Sequence rolling = read_c3d(shared_path("c3d/03_rolling.c3d"), &info);
  PreprocessReport report;
  const Sequence out = preprocess_sequence(rolling, PreprocessOptions(), info.metres_per_unit(), &report);
  EXPECT_EQ(out.num_frames(), 385);  // ceil(2305 / 6)
  EXPECT_NEAR(out.frame_rate, 175.0 / 6, 1e-12);
  EXPECT_EQ(report.output_frames, 385);
  EXPECT_NEAR(report.output_rate, 175.0 / 6, 1e-12);
  EXPECT_NE(report.BriefReport().find("385 frames"), std::string::npos) << report.BriefReport();
  EXPECT_TRUE(out.values.row(1).isApprox(rolling.values.row(6)) || out.values.row(1).hasNaN());
}

TEST(Preprocess, BlockAverageIgnoresNaNs) {
  RowMatrix v(8, 2);
  v << 1, kNaN,  //
      kNaN, kNaN,  //
      3, kNaN,     //
      kNaN, kNaN,  //
      10, 1,       //
      20, 2,       //
      30, 3,       //
      40, 4;
  PreprocessOptions o;
  o.fps = 30;
  o.resample = ResampleMode::kBlockAverage;
  const Sequence out = preprocess_sequence(table(v, 120), o);
  ASSERT_EQ(out.num_frames(), 2);
  EXPECT_DOUBLE_EQ(out.values(0, 0), 2.0);       // mean of the observed 1 and 3
  EXPECT_TRUE(std::isnan(out.values(0, 1)));     // nothing observed in the block
  EXPECT_DOUBLE_EQ(out.values(1, 0), 25.0);
  EXPECT_DOUBLE_EQ(out.values(1, 1), 2.5);
  EXPECT_DOUBLE_EQ(out.frame_rate, 30.0);
}

TEST(Preprocess, BlockAverageByHand) {
  RowMatrix v(8, 1);
  v << 1, kNaN, 3, kNaN, kNaN, kNaN, kNaN, kNaN;
  PreprocessOptions o;
  o.fps = 30;
  o.resample = ResampleMode::kBlockAverage;
  const Sequence out = preprocess_sequence(table(v, 120), o);
  ASSERT_EQ(out.num_frames(), 2);
  EXPECT_DOUBLE_EQ(out.values(0, 0), 2.0);
  EXPECT_TRUE(std::isnan(out.values(1, 0)));
  o.resample = ResampleMode::kDecimate;
  const Sequence picked = preprocess_sequence(table(v, 120), o);
  EXPECT_DOUBLE_EQ(picked.values(0, 0), 1.0);
  EXPECT_TRUE(std::isnan(picked.values(1, 0)));
}

TEST(Preprocess, DefaultSkeletonDropsEndSitesAndZeroBones) {
  SKIP_WITHOUT_SHARED("cmu/35_01.bvh");
  const Sequence bvh = read_bvh(shared_path("cmu/35_01.bvh"));
  const Sequence out = preprocess_sequence(bvh, PreprocessOptions());
  EXPECT_EQ(out.num_frames(), 90);  // ceil(359 / 4)
  for (const std::string& j : out.joints) {
    EXPECT_EQ(j.find("_end"), std::string::npos) << j;
    EXPECT_NE(j, "LHipJoint");  // sits on the hips: a zero bone
  }
  EXPECT_EQ(out.joints.front(), "Hips");
  EXPECT_LT(out.joints.size(), bvh.joints.size());
  ASSERT_EQ(out.joint_parent.size(), out.joints.size());
  for (size_t j = 1; j < out.joints.size(); ++j) EXPECT_LT(out.joint_parent[j], static_cast<int>(j));
  EXPECT_EQ(out.num_channels(), 3 * static_cast<int>(out.joints.size()));
}

TEST(Preprocess, KeepByNameRootRelativeAndCrop) {
  SKIP_WITHOUT_SHARED("cmu_amc/35_01.amc");
  const AsfSkeleton skeleton = read_asf(shared_path("cmu_amc/35.asf"));
  const Sequence amc = read_amc(shared_path("cmu_amc/35_01.amc"), skeleton);
  PreprocessOptions o;
  o.keep = {"root", "lfemur", "ltibia"};
  o.root_relative = true;
  o.fps = 120;
  o.first_frame = 10;
  o.last_frame = 19;
  const Sequence out = preprocess_sequence(amc, o);
  ASSERT_EQ(out.joints, (std::vector<std::string>{"lfemur", "ltibia"}));  // the root, all zero, is dropped
  EXPECT_EQ(out.joint_parent, (std::vector<int>{-1, 0}));
  ASSERT_EQ(out.num_frames(), 10);
  const int knee = 3 * 4;  // lfemur is joint 4 of the raw sequence
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.values(0, k), amc.values(10, knee + k) - amc.values(10, k), 1e-12);
  o.keep = {"nose"};
  expect_input_error([&] { preprocess_sequence(amc, o); }, {"--joints", "'nose'", "root"});
  o.keep.clear();
  o.last_frame = 1000;
  expect_input_error([&] { preprocess_sequence(amc, o); }, {"--first-frame", "1000"});
}

TEST(Preprocess, HeadingAlignmentTurnsTheHipsOntoOneAxis) {
  SKIP_WITHOUT_SHARED("cmu_amc/35_01.amc");
  const Sequence amc = read_amc(shared_path("cmu_amc/35_01.amc"), read_asf(shared_path("cmu_amc/35.asf")));
  PreprocessOptions o;
  o.align_heading = true;
  o.fps = -1;
  const Sequence out = preprocess_sequence(amc, o);
  const int l = 3 * 3, r = 3 * 2;  // lhipjoint, rhipjoint in the raw order (root, lowerback, rhipjoint, lhipjoint)
  ASSERT_EQ(amc.joints[3], "lhipjoint");
  const int li = static_cast<int>(std::find(out.joints.begin(), out.joints.end(), "lhipjoint") - out.joints.begin());
  const int ri = static_cast<int>(std::find(out.joints.begin(), out.joints.end(), "rhipjoint") - out.joints.begin());
  for (int f = 0; f < out.num_frames(); f += 50) {
    EXPECT_GT(out.values(f, 3 * ri + 2) - out.values(f, 3 * li + 2), 0) << f;       // along +z (y is up)
    EXPECT_NEAR(out.values(f, 3 * ri + 0) - out.values(f, 3 * li + 0), 0, 1e-9) << f;  // nothing along x
    EXPECT_NEAR(out.values(f, 3 * ri + 1), amc.values(f, r + 1), 1e-9);             // heights unchanged
    EXPECT_NEAR(out.values(f, 3 * li + 1), amc.values(f, l + 1), 1e-9);
  }
}

TEST(Preprocess, UnitsFromTheFileOrAScale) {
  RowMatrix v(2, 3);
  v << 1000, 2000, -500, 0, 10, 20;
  Sequence s = table(v, 0);
  PreprocessOptions o;
  o.unit = "m";
  const Sequence metres = preprocess_sequence(s, o, 1e-3);
  EXPECT_DOUBLE_EQ(metres.values(0, 1), 2.0);
  o.unit = "";
  o.scale = 0.5;
  EXPECT_DOUBLE_EQ(preprocess_sequence(s, o).values(1, 2), 10.0);
  o.unit = "mm";
  expect_input_error([&] { preprocess_sequence(s, o); }, {"t.csv", "does not say its length unit"});
  o.unit = "furlong";
  expect_input_error([&] { preprocess_sequence(s, o, 1.0); }, {"unit", "furlong"});
}

}  // namespace
}  // namespace switchdyn
