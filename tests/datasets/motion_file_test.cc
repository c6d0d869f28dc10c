#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "datasets/motion_file.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;
using testing_util::shared_path;

TEST(MotionFile, DispatchesOnTheExtension) {
  SKIP_WITHOUT_SHARED("cmu/35_01.bvh");
  LoadOptions o;
  PreprocessReport report;
  const Sequence bvh = load_motion_file(shared_path("cmu/35_01.bvh"), o, &report);
  EXPECT_DOUBLE_EQ(report.output_rate, 30.0);
  EXPECT_EQ(bvh.num_frames(), 90);
  o.skeleton = shared_path("cmu_amc/35.asf");
  o.preprocess.unit = "m";
  const Sequence amc = load_motion_file(shared_path("cmu_amc/35_01.amc"), o, &report);
  EXPECT_EQ(amc.num_frames(), 90);  // ceil(358 / 4)
  EXPECT_NEAR(report.unit_factor, 0.0254 / 0.45, 1e-12);
  const Sequence c3d = load_motion_file(shared_path("c3d/85_02.c3d"), o, &report);
  EXPECT_NEAR(report.unit_factor, 1e-3, 1e-15);
  EXPECT_EQ(c3d.num_frames(), 203);  // ceil(810 / 4)
  LoadOptions plain;
  const Sequence csv = load_motion_file(shared_path("pendulum/pendulum.csv"), plain);
  EXPECT_EQ(csv.num_frames(), 205);  // no rate in a CSV: every frame
}

TEST(MotionFile, ExplainsWhatIsMissingOrUnknown) {
  const std::string path = testing_util::write_temp("motion.xyz", "1 2 3\n");
  expect_input_error([&] { load_motion_file(path, LoadOptions()); }, {"motion.xyz", "'.xyz'", ".bvh .amc .c3d .csv .npy"});
  const std::string amc = testing_util::write_temp("walk.amc", "1\nroot 0 0 0 0 0 0\n");
  expect_input_error([&] { load_motion_file(amc, LoadOptions()); }, {"walk.amc", ".asf skeleton"});
}

TEST(MotionFile, ExpandsFoldersToSortedMotionFiles) {
  const std::string folder = testing_util::temp_dir() + "/motions";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (const char* name : {"b.c3d", "a.BVH", "notes.txt", "c.npy"}) testing_util::write_temp(std::string("motions/") + name, "");
  const std::string single = testing_util::write_temp("single.csv", "x\n1\n");
  const std::vector<std::string> files = expand_motion_paths({folder, single});
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "a.BVH");
  EXPECT_EQ(std::filesystem::path(files[1]).filename(), "b.c3d");
  EXPECT_EQ(std::filesystem::path(files[2]).filename(), "c.npy");
  std::filesystem::remove(folder + "/a.BVH");
  std::filesystem::remove(folder + "/b.c3d");
  std::filesystem::remove(folder + "/c.npy");
  expect_input_error([&] { expand_motion_paths({folder}); }, {"holds no motion files"});
}

TEST(MotionFile, LoadsLongFilesWithTheirDefaultResampling) {
  // Conversion speed is measured by the benchmark (bench/), not asserted here.
  SKIP_WITHOUT_SHARED("c3d/135_02.c3d");
  LoadOptions o;
  o.skeleton = shared_path("cmu_amc/49.asf");
  PreprocessReport report;
  const Sequence c3d = load_motion_file(shared_path("c3d/135_02.c3d"), o, &report);
  EXPECT_EQ(report.source_frames, 5202);
  EXPECT_EQ(c3d.num_frames(), report.output_frames);
  EXPECT_NEAR(c3d.frame_rate, 30.0, 1e-9);
  const Sequence amc = load_motion_file(shared_path("cmu_amc/49_18.amc"), o, &report);
  EXPECT_EQ(report.source_frames, 1102);
  EXPECT_EQ(amc.num_frames(), (1102 + 3) / 4);
}

}  // namespace
}  // namespace switchdyn
