// BVH export: fitted rotations written as BVH, read back with read_bvh, give the positions.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>

#include "datasets/bvh.h"
#include "datasets/bvh_writer.h"
#include "datasets/motion_file.h"

namespace switchdyn {
namespace {

std::string shared(const std::string& relative) { return std::string(SWITCHDYN_SHARED_DATASETS) + "/" + relative; }

std::string temp_path(const std::string& name) {
  const std::string dir = std::string(SWITCHDYN_TEST_TMP) + "/viz_bvh_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

// Largest distance between same-named joints of two sequences (over the joints of `want`).
double max_joint_error(const Sequence& want, const Sequence& got) {
  double worst = 0;
  for (size_t c = 0; c + 2 < want.columns.size(); c += 3) {
    const auto it = std::find(got.columns.begin(), got.columns.end(), want.columns[c]);
    EXPECT_NE(it, got.columns.end()) << want.columns[c];
    if (it == got.columns.end()) continue;
    const long g = it - got.columns.begin();
    for (long t = 0; t < want.num_frames(); ++t) {
      worst = std::max(worst, (want.values.row(t).segment<3>(c) - got.values.row(t).segment<3>(g)).norm());
    }
  }
  return worst;
}

// A small rig: hips with two legs and a spine (so Wahba's problem at the hips), random poses.
TEST(BvhExport, SyntheticPosesComeBackThroughReadBvh) {
  BvhRig rig;
  auto add = [&](const std::string& name, int parent, Eigen::Vector3d offset, bool end = false) {
    rig.joints.push_back({name, parent, offset, end, "ZXY"});
  };
  add("hips", -1, Eigen::Vector3d::Zero());
  add("lknee", 0, {0.1, -0.45, 0.02});
  add("lfoot", 1, {0, -0.42, 0});
  add("lfoot_end", 2, {0, 0, 0.12}, true);
  add("rknee", 0, {-0.1, -0.45, 0.02});
  add("rfoot", 4, {0, -0.42, 0});
  add("neck", 0, {0, 0.5, 0});
  add("head", 6, {0, 0.2, 0.05});
  // Positions by forward kinematics of random rotations.
  std::mt19937 random(7);
  std::normal_distribution<double> angle(0.0, 0.5);
  const int frames = 12;
  Sequence positions;
  for (const BvhRigJoint& j : rig.joints) {
    if (j.end_site) continue;
    for (const char* axis : {"_x", "_y", "_z"}) positions.columns.push_back(j.name + axis);
  }
  positions.values.resize(frames, static_cast<long>(positions.columns.size()));
  for (int t = 0; t < frames; ++t) {
    std::vector<Eigen::Matrix3d> world(rig.joints.size());
    std::vector<Eigen::Vector3d> x(rig.joints.size());
    long c = 0;
    for (size_t j = 0; j < rig.joints.size(); ++j) {
      const Eigen::Matrix3d local = (Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitY())).toRotationMatrix();
      const int p = rig.joints[j].parent;
      world[j] = p < 0 ? local : world[p] * local;
      x[j] = p < 0 ? Eigen::Vector3d(0.1 * t, 0.9, 0) : x[p] + world[p] * rig.joints[j].offset;
      if (rig.joints[j].end_site) continue;
      positions.values.row(t).segment<3>(c) = x[j].transpose();
      c += 3;
    }
  }
  BvhFitOptions options;
  options.frame_rate = 30;
  const BvhExport fit = fit_bvh_export(rig, positions, options);
  EXPECT_EQ(fit.matched_joints, 7);
  EXPECT_LT(fit.max_error, 1e-9);
  const std::string path = temp_path("synthetic.bvh");
  write_bvh(path, fit);
  const Sequence back = read_bvh(path);
  EXPECT_DOUBLE_EQ(back.frame_rate, 30.0);
  EXPECT_EQ(back.num_frames(), frames);
  EXPECT_LT(max_joint_error(positions, back), 1e-5);  // six decimals in the file
}

// The CMU walk, preprocessed as the model sees it (30 fps, End Sites and zero-length joints
// dropped), exported on the file's own skeleton and read back.
TEST(BvhExport, CmuWalkRoundTripsWithTheInputTwist) {
  const std::string file = shared("cmu/35_01.bvh");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no " << file;
  LoadOptions load;
  const Sequence positions = load_motion_file(file, load);
  ASSERT_GT(positions.num_frames(), 50);
  BvhRigMotion input = read_bvh_rig(file);
  // The rig agrees with read_bvh's forward kinematics (same names, same tree).
  const Sequence raw = read_bvh(file);
  ASSERT_EQ(input.rig.joints.size(), raw.joints.size());
  for (size_t j = 0; j < raw.joints.size(); ++j) EXPECT_EQ(input.rig.joints[j].name, raw.joints[j]);
  ASSERT_EQ(input.local_rotations.size(), static_cast<size_t>(raw.num_frames()));

  BvhFitOptions options;
  options.frame_rate = positions.frame_rate;
  for (const auto& local : input.local_rotations) options.twist_world_rotations.push_back(world_rotations(input.rig, local));
  options.twist_step = raw.frame_rate / positions.frame_rate;
  const BvhExport fit = fit_bvh_export(input.rig, positions, options);
  EXPECT_GT(fit.matched_joints, 20);
  const std::string path = temp_path("35_01_export.bvh");
  write_bvh(path, fit);
  const Sequence back = read_bvh(path);
  EXPECT_EQ(back.num_frames(), positions.num_frames());
  // Body height is about 30 file units (inches-ish): a thousandth of a unit is far below a millimetre.
  EXPECT_LT(max_joint_error(positions, back), 1e-3);

  // With the input's twist, the rotations are the input's own: the exported file's rotations
  // reproduce the original's End Sites (which the positions did not give) too.
  const Sequence original_frames = [&] {
    Sequence s = raw;
    s.values.resize(positions.num_frames(), raw.num_channels());
    for (long t = 0; t < positions.num_frames(); ++t) s.values.row(t) = raw.values.row(std::lround(t * options.twist_step));
    return s;
  }();
  Sequence ends;
  for (size_t j = 0; j < raw.joints.size(); ++j) {
    if (raw.joints[j].find(kEndSiteSuffix) == std::string::npos) continue;
    for (int k = 0; k < 3; ++k) ends.columns.push_back(original_frames.columns[3 * j + k]);
  }
  ends.values.resize(original_frames.num_frames(), static_cast<long>(ends.columns.size()));
  for (size_t c = 0; c < ends.columns.size(); ++c) {
    const long from = std::find(raw.columns.begin(), raw.columns.end(), ends.columns[c]) - raw.columns.begin();
    ends.values.col(static_cast<long>(c)) = original_frames.values.col(from);
  }
  ASSERT_GT(ends.num_channels(), 0);
  EXPECT_LT(max_joint_error(ends, back), 0.05);
}

// CMU 35_01 in Acclaim form: sibling bones turn independently, which the export's "_base"
// joints carry, so the positions come back exactly.
TEST(BvhExport, AsfSkeletonRoundTrips) {
  const std::string asf = shared("cmu_amc/35.asf"), amc = shared("cmu_amc/35_01.amc");
  if (!std::filesystem::exists(asf) || !std::filesystem::exists(amc)) GTEST_SKIP() << "no " << asf;
  LoadOptions load;
  load.skeleton = asf;
  const Sequence positions = load_motion_file(amc, load);
  BvhFitOptions options;
  options.frame_rate = positions.frame_rate;
  const BvhExport fit = fit_bvh_export(rig_from_asf(read_asf(asf)), positions, options);
  EXPECT_EQ(fit.matched_joints, positions.num_channels() / 3);
  const std::string path = temp_path("35_01_asf.bvh");
  write_bvh(path, fit);
  EXPECT_LT(max_joint_error(positions, read_bvh(path)), 1e-4);
}

TEST(BvhExport, NoMatchingJointIsAnInputError) {
  BvhRig rig;
  rig.joints.push_back({"hips", -1, Eigen::Vector3d::Zero(), false, "ZXY"});
  Sequence positions;
  positions.name = "gen";
  positions.columns = {"x", "y"};
  positions.values = RowMatrix::Zero(2, 2);
  EXPECT_THROW(fit_bvh_export(rig, positions, {}), std::exception);
}

}  // namespace
}  // namespace switchdyn
