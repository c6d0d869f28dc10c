#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "datasets/asf_amc.h"
#include "datasets/bvh.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;
using testing_util::expect_rigid_bones;
using testing_util::index_of;
using testing_util::joint;
using testing_util::shared_path;

constexpr double kPi = 3.14159265358979323846;

// Bone a: 2 units up from the root; bone b: 1 unit along x from a's end, its local axes
// turned by `b_axis` (angles then order).
std::string small_asf(const std::string& b_axis = "0 0 90 XYZ", const std::string& angle = "deg") {
  return "# test skeleton\r\n:version 1.10\r\n:name T\r\n:units\r\n  mass 1.0\r\n  length 0.5\r\n  angle " + angle +
         "\r\n:documentation\r\n  anything\r\n:root\r\n  order TX TY TZ RX RY RZ\r\n  axis XYZ\r\n  position 0 0 0\r\n"
         "  orientation 0 0 0\r\n:bonedata\r\n  begin\r\n    id 1\r\n    name a\r\n    direction 0 1 0\r\n    length 2\r\n"
         "    axis 0 0 0 XYZ\r\n    dof rx ry rz\r\n    limits (-180 180)\r\n           (-180 180)\r\n           (-180 180)\r\n  end\r\n"
         "  begin\r\n    id 2\r\n    name b\r\n    direction 1 0 0\r\n    length 1\r\n    axis " + b_axis +
         "\r\n    dof rx ry rz\r\n  end\r\n:hierarchy\r\n  begin\r\n    root a\r\n    a b\r\n  end\r\n";
}


Sequence pose(const std::string& asf, const std::string& amc_frame) {
  const AsfSkeleton skeleton = parse_asf(asf, "t.asf");
  return parse_amc(":FULLY-SPECIFIED\n:DEGREES\n1\n" + amc_frame, "t.amc", skeleton);
}

TEST(AsfAmc, ZeroPoseAddsDirectionsTimesLengths) {
  const Sequence s = pose(small_asf(), "root 1 2 3 0 0 0\na 0 0 0\nb 0 0 0\n");
  ASSERT_EQ(s.joints, (std::vector<std::string>{"root", "a", "b"}));
  EXPECT_EQ(s.joint_parent, (std::vector<int>{-1, 0, 1}));
  EXPECT_LT((joint(s, 0, 0) - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((joint(s, 0, 1) - Eigen::Vector3d(1, 4, 3)).norm(), 1e-12);
  EXPECT_LT((joint(s, 0, 2) - Eigen::Vector3d(2, 4, 3)).norm(), 1e-12);
}

TEST(AsfAmc, SingleRotatedJointsByHand) {
  // a: rx 90 turns (0,2,0) to (0,0,2) and carries b along: b ends at (1,0,2).
  Sequence s = pose(small_asf(), "root 0 0 0 0 0 0\na 90 0 0\n");
  EXPECT_LT((joint(s, 0, 1) - Eigen::Vector3d(0, 0, 2)).norm(), 1e-12);
  EXPECT_LT((joint(s, 0, 2) - Eigen::Vector3d(1, 0, 2)).norm(), 1e-12);
  // b's axis is turned 90 degrees about z, so its local x is the world's y: rx 90 on b is a
  // quarter turn about world y, taking its direction (1,0,0) to (0,0,-1).
  s = pose(small_asf(), "root 0 0 0 0 0 0\nb 90 0 0\n");
  EXPECT_LT((joint(s, 0, 2) - Eigen::Vector3d(0, 2, -1)).norm(), 1e-12);
}

Eigen::Vector3d unit_axis(char axis) {
  return axis == 'X' ? Eigen::Vector3d::UnitX() : axis == 'Y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
}

TEST(AsfAmc, EveryAxisOrderBuildsCFirstListedFirst) {
  const double axis_deg[3] = {30, 45, 60};
  for (const std::string order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    const Sequence s = pose(small_asf("30 45 60 " + order), "b 10 20 30\n");
    Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
    for (char axis : order) c = Eigen::AngleAxisd(axis_deg[axis - 'X'] * kPi / 180, unit_axis(axis)).toRotationMatrix() * c;
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    const double dof_deg[3] = {10, 20, 30};
    for (int k = 0; k < 3; ++k) m = Eigen::AngleAxisd(dof_deg[k] * kPi / 180, unit_axis("XYZ"[k])).toRotationMatrix() * m;
    const Eigen::Vector3d expected = Eigen::Vector3d(0, 2, 0) + c * m * c.transpose() * Eigen::Vector3d(1, 0, 0);
    EXPECT_LT((joint(s, 0, 2) - expected).norm(), 1e-12) << order;
  }
}

TEST(AsfAmc, RadiansAndUnits) {
  const AsfSkeleton skeleton = parse_asf(small_asf("0 0 1.5707963267948966 XYZ", "rad"), "r.asf");
  EXPECT_NEAR(skeleton.metres_per_unit(), 0.0254 / 0.5, 1e-15);
  const Sequence s = parse_amc("1\nb 1.5707963267948966 0 0\n", "r.amc", skeleton);
  EXPECT_LT((joint(s, 0, 2) - Eigen::Vector3d(0, 2, -1)).norm(), 1e-12);
}

TEST(AsfAmc, BareCrAndMixedLineEndings) {
  const AsfSkeleton skeleton = parse_asf(small_asf(), "t.asf");
  const Sequence s = parse_amc(":DEGREES\r1\rroot 0 0 0 0 0 0\r\na 90 0 0\n2\r\nroot 0 0 0 0 0 0\r", "cr.amc", skeleton);
  ASSERT_EQ(s.num_frames(), 2);
  EXPECT_LT((joint(s, 0, 1) - Eigen::Vector3d(0, 0, 2)).norm(), 1e-12);
  EXPECT_LT((joint(s, 1, 1) - Eigen::Vector3d(0, 2, 0)).norm(), 1e-12);
}

TEST(AsfAmc, ContradictionsNameFileAndLine) {
  const AsfSkeleton skeleton = parse_asf(small_asf(), "t.asf");
  expect_input_error([&] { parse_amc("1\nroot 0 0 0 0 0 0\nc 1 2 3\n", "x.amc", skeleton); }, {"x.amc:3:", "bone 'c'", "not in the skeleton"});
  expect_input_error([&] { parse_amc("1\nroot 0 0 0 0 0 0\na 1 2\n", "y.amc", skeleton); }, {"y.amc:3:", "expected 3 values", "found 2"});
  expect_input_error([&] { parse_amc("a 1 2 3\n", "z.amc", skeleton); }, {"z.amc:1:", "frame number"});
  std::string bad = small_asf();
  bad.replace(bad.find("    a b"), 7, "    a q");
  expect_input_error([&] { parse_asf(bad, "bad.asf"); }, {"bad.asf:38:", "'q'"});
  std::string cut = small_asf();
  cut = cut.substr(0, cut.find("  end\r\n  begin"));
  expect_input_error([&] { parse_asf(cut, "cut.asf"); }, {"cut.asf:", "expected 'end'"});
}

TEST(AsfAmc, TruncatedRealAmcNamesTheLine) {
  SKIP_WITHOUT_SHARED("cmu_amc/35_01.amc");
  const AsfSkeleton skeleton = read_asf(shared_path("cmu_amc/35.asf"));
  const std::string bytes = testing_util::read_bytes(shared_path("cmu_amc/35_01.amc"));
  // Cut in the middle of a bone line: that line then has too few values.
  const size_t cut = bytes.find("lfemur", bytes.size() / 2) + 12;
  const std::string path = testing_util::write_temp("truncated.amc", bytes.substr(0, cut));
  expect_input_error([&] { read_amc(path, skeleton); }, {"truncated.amc:", "bone 'lfemur'", "expected 3 values"});
}


TEST(AsfAmc, RealFilesFrameCountsAndRigidBones) {
  const std::pair<std::string, int> files[] = {{"35_01", 358}, {"49_18", 1102}, {"49_19", 957}, {"49_20", 898}};
  for (const auto& [name, frames] : files) {
    SKIP_WITHOUT_SHARED("cmu_amc/" + name + ".amc");
    const AsfSkeleton skeleton = read_asf(shared_path("cmu_amc/" + name.substr(0, 2) + ".asf"));
    EXPECT_NEAR(skeleton.metres_per_unit(), 0.0254 / 0.45, 1e-12);
    const Sequence s = read_amc(shared_path("cmu_amc/" + name + ".amc"), skeleton);
    EXPECT_EQ(s.num_frames(), frames) << name;
    EXPECT_EQ(s.joints.size(), 31u);
    EXPECT_DOUBLE_EQ(s.frame_rate, 120.0);
    expect_rigid_bones(s, 1e-9);
  }
}

TEST(AsfAmc, Walking3501HasFeetOnTheFloorAndHeadAboveHips) {
  SKIP_WITHOUT_SHARED("cmu_amc/35_01.amc");
  const Sequence s = read_amc(shared_path("cmu_amc/35_01.amc"), read_asf(shared_path("cmu_amc/35.asf")));
  const int up = 1;  // the ASF directions put the spine along +y
  const int head = index_of(s, "head"), hips = index_of(s, "root");
  const int feet[] = {index_of(s, "ltoes"), index_of(s, "rtoes"), index_of(s, "lfoot"), index_of(s, "rfoot")};
  double floor = 1e9;
  for (int f = 0; f < s.num_frames(); ++f) {
    for (int foot : feet) floor = std::min(floor, s.values(f, 3 * foot + up));
  }
  const double height = s.values(0, 3 * head + up) - floor;
  EXPECT_GT(height, 20.0);
  for (int f = 0; f < s.num_frames(); ++f) {
    EXPECT_GT(s.values(f, 3 * head + up), s.values(f, 3 * hips + up) + 0.2 * height) << f;
    double lowest = 1e9;
    for (int foot : feet) lowest = std::min(lowest, s.values(f, 3 * foot + up));
    EXPECT_LT(lowest - floor, 0.1 * height) << "no foot near the floor in frame " << f;
  }
}

// The BVH conversion of 35_01 is the same take (its first frame an added T-pose), with BVH
// joints at the start of the ASF bones: BVH "LeftLeg" (the knee) is the end of ASF "lfemur".
TEST(AsfAmc, AgreesWithTheBvhConversionOfTheSameTake) {
  SKIP_WITHOUT_SHARED("cmu_amc/35_01.amc");
  SKIP_WITHOUT_SHARED("cmu/35_01.bvh");
  const Sequence amc = read_amc(shared_path("cmu_amc/35_01.amc"), read_asf(shared_path("cmu_amc/35.asf")));
  const Sequence bvh = read_bvh(shared_path("cmu/35_01.bvh"));
  ASSERT_EQ(bvh.num_frames(), amc.num_frames() + 1);
  const std::pair<const char*, const char*> same[] = {
      {"root", "Hips"}, {"lhipjoint", "LeftUpLeg"}, {"lfemur", "LeftLeg"}, {"ltibia", "LeftFoot"}, {"lfoot", "LeftToeBase"},
      {"rfemur", "RightLeg"}, {"rtibia", "RightFoot"}, {"lowerback", "Spine"}, {"upperback", "Spine1"}};
  for (const auto& [a, b] : same) {
    const int ja = index_of(amc, a), jb = index_of(bvh, b);
    double worst = 0.0;
    for (int f = 0; f < amc.num_frames(); ++f) worst = std::max(worst, (joint(amc, f, ja) - joint(bvh, f + 1, jb)).norm());
    EXPECT_LT(worst, 0.05) << a << " vs " << b;  // units of 5.6 cm: within 3 mm
  }
}

}  // namespace
}  // namespace switchdyn
