#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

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

// Root at the origin (6 channels), joint A one unit up with three rotation channels in
// `order`, and an End Site two units along z from A.
std::string two_joint_bvh(const std::string& order, const std::string& frames, int num_frames = 1) {
  std::string channels;
  for (char axis : order) channels += std::string(" ") + axis + "rotation";
  return "HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\r\n"
         "\tJOINT A\r\n\t{\r\n\t\tOFFSET 0 1 0\r\n\t\tCHANNELS 3" + channels + "\r\n\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 0 2\r\n\t\t}\r\n\t}\r\n}\r\n"
         "MOTION\r\nFrames: " + std::to_string(num_frames) + "\r\nFrame Time: 0.0083333\r\n" + frames;
}


Eigen::Vector3d unit_axis(char axis) {
  return axis == 'X' ? Eigen::Vector3d::UnitX() : axis == 'Y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
}

TEST(Bvh, ZeroPoseIsTheSumOfOffsets) {
  const Sequence s = parse_bvh(two_joint_bvh("ZYX", "0 0 0 0 0 0 0 0 0\r\n"), "zero.bvh");
  ASSERT_EQ(s.joints, (std::vector<std::string>{"Hips", "A", std::string("A") + kEndSiteSuffix}));
  EXPECT_EQ(s.joint_parent, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(s.columns[3], "A_x");
  EXPECT_DOUBLE_EQ(s.frame_rate, 120.0);
  EXPECT_TRUE(joint(s, 0, 1).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(joint(s, 0, 2).isApprox(Eigen::Vector3d(0, 1, 2)));
}

TEST(Bvh, RootChannelsTranslateAndRotateTheTree) {
  // Root at (1, 2, 3) turned 90 degrees about z: A's offset (0, 1, 0) points along -x.
  const Sequence s = parse_bvh(two_joint_bvh("ZYX", "1 2 3 90 0 0 0 0 0\n"), "root.bvh");
  EXPECT_TRUE(joint(s, 0, 0).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_LT((joint(s, 0, 1) - Eigen::Vector3d(0, 2, 3)).norm(), 1e-12);
}

TEST(Bvh, SingleRotatedJointByHand) {
  // A: Zrotation 90 then Xrotation 90 (R = Rz·Rx): Rx takes (0,0,2) to (0,-2,0), Rz to (2,0,0).
  const Sequence s = parse_bvh(two_joint_bvh("ZYX", "0 0 0 0 0 0 90 0 90\n"), "one.bvh");
  EXPECT_LT((joint(s, 0, 2) - Eigen::Vector3d(2, 1, 0)).norm(), 1e-12);
}

TEST(Bvh, EveryRotationOrderComposesInTheListedOrder) {
  for (const std::string order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    const double a[3] = {30, 45, 60};
    const Sequence s = parse_bvh(two_joint_bvh(order, "0 0 0 0 0 0 30 45 60\n"), "order.bvh");
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 3; ++k) r = r * Eigen::AngleAxisd(a[k] * kPi / 180, unit_axis(order[k])).toRotationMatrix();
    const Eigen::Vector3d expected = Eigen::Vector3d(0, 1, 0) + r * Eigen::Vector3d(0, 0, 2);
    EXPECT_LT((joint(s, 0, 2) - expected).norm(), 1e-12) << order;
  }
}

TEST(Bvh, TooFewValuesInAFrameNamesTheLine) {
  const std::string text = two_joint_bvh("ZYX", "0 0 0 0 0 0 0 0 0\r\n0 0 0 0 0 0 0 0\r\n", 2);
  expect_input_error([&] { parse_bvh(text, "short.bvh"); }, {"short.bvh:20:", "expected 9 channel values", "found 8"});
}

TEST(Bvh, FrameCountMismatchAndBadKeywordsAreErrors) {
  expect_input_error([&] { parse_bvh(two_joint_bvh("ZYX", "0 0 0 0 0 0 0 0 0\n", 3), "count.bvh"); },
                     {"count.bvh:", "expected 3 frames", "found 1"});
  expect_input_error([&] { parse_bvh("HIERARCHY\nROOT a\n{\nOFSET 0 0 0\n}\n", "kw.bvh"); }, {"kw.bvh:4:", "OFSET"});
  expect_input_error([&] { parse_bvh(two_joint_bvh("ZYX", "0 0 0 0 0 0 0 0 x\n"), "num.bvh"); }, {"num.bvh:19:", "'x'"});
  expect_input_error([&] { parse_bvh("HIERARCHY\nROOT a\n{\n", "cut.bvh"); }, {"cut.bvh:3:", "end of the file"});
}

TEST(Bvh, TruncatedRealFileNamesFileAndLine) {
  SKIP_WITHOUT_SHARED("cmu/35_01.bvh");
  const std::string bytes = testing_util::read_bytes(shared_path("cmu/35_01.bvh"));
  const std::string path = testing_util::write_temp("truncated.bvh", bytes.substr(0, bytes.size() / 2));
  expect_input_error([&] { read_bvh(path); }, {"truncated.bvh:", "expected"});
}


TEST(Bvh, RealFilesKeepBoneLengthsInEveryFrame) {
  for (const std::string name : {"35_01", "35_02", "35_17", "35_23", "64_29"}) {
    SKIP_WITHOUT_SHARED("cmu/" + name + ".bvh");
    const Sequence s = read_bvh(shared_path("cmu/" + name + ".bvh"));
    EXPECT_DOUBLE_EQ(s.frame_rate, 120.0);
    EXPECT_EQ(s.joints.size(), 38u) << name;  // 31 joints and 7 End Sites
    expect_rigid_bones(s, 1e-9);
  }
}

TEST(Bvh, Walking3501HasFeetOnTheFloorAndHeadAboveHips) {
  SKIP_WITHOUT_SHARED("cmu/35_01.bvh");
  const Sequence s = read_bvh(shared_path("cmu/35_01.bvh"));
  ASSERT_EQ(s.num_frames(), 359);
  const int up = 1;  // BVH is y-up: y is the axis along which the head sits above the feet
  const int head = index_of(s, "Head"), hips = index_of(s, "Hips");
  const int feet[] = {index_of(s, "LeftToeBase"), index_of(s, "RightToeBase"), index_of(s, "LeftFoot"), index_of(s, "RightFoot")};
  double floor = 1e9;
  for (int f = 0; f < s.num_frames(); ++f) {
    for (int foot : feet) floor = std::min(floor, s.values(f, 3 * foot + up));
  }
  const double height = s.values(1, 3 * head + up) - floor;
  EXPECT_GT(height, 20.0);  // about 1.6 m in CMU units of 5.6 cm
  for (int f = 0; f < s.num_frames(); ++f) {
    EXPECT_GT(s.values(f, 3 * head + up), s.values(f, 3 * hips + up) + 0.2 * height) << f;
    double lowest = 1e9;
    for (int foot : feet) lowest = std::min(lowest, s.values(f, 3 * foot + up));
    EXPECT_LT(lowest - floor, 0.1 * height) << "no foot near the floor in frame " << f;
  }
}

}  // namespace
}  // namespace switchdyn
