#pragma once
// Helpers shared by the dataset tests: scratch files, InputError checks, skeleton checks.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "datasets/errors.h"
#include "datasets/sequence.h"

namespace switchdyn {
namespace testing_util {

inline std::string shared_path(const std::string& relative) { return std::string(SWITCHDYN_SHARED_DATASETS) + "/" + relative; }

inline bool shared_exists(const std::string& relative) { return std::filesystem::exists(shared_path(relative)); }

// A scratch folder of this process: CTest may run the discovered tests and the whole binary
// side by side, and they must not write over each other's files.
inline std::string temp_dir() {
  const std::string dir = std::string(SWITCHDYN_TEST_TMP) + "/datasets_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string write_temp(const std::string& name, const std::string& bytes) {
  const std::string path = temp_dir() + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs `action`, expecting an InputError whose message holds every one of `parts`.
inline void expect_input_error(const std::function<void()>& action, const std::vector<std::string>& parts) {
  try {
    action();
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << "message: " << e.what() << "\nmissing: " << part;
    }
  }
}

// Index of the named joint (a test failure when there is none).
inline int index_of(const Sequence& s, const std::string& name) {
  const auto at = std::find(s.joints.begin(), s.joints.end(), name);
  EXPECT_NE(at, s.joints.end()) << name;
  return static_cast<int>(at - s.joints.begin());
}

// World position of joint j in a frame of a skeleton sequence.
inline Eigen::Vector3d joint(const Sequence& s, int frame, int j) {
  return s.values.row(frame).segment<3>(3 * j).transpose();
}

// Distance of each joint to its parent, frame by frame, stays what the first frame says.
inline void expect_rigid_bones(const Sequence& s, double relative) {
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const int p = s.joint_parent[j];
    if (p < 0) continue;
    const double rest = (joint(s, 0, static_cast<int>(j)) - joint(s, 0, p)).norm();
    for (int f = 1; f < s.num_frames(); ++f) {
      ASSERT_NEAR((joint(s, f, static_cast<int>(j)) - joint(s, f, p)).norm(), rest, relative * std::max(rest, 1.0))
          << s.joints[j] << " frame " << f;
    }
  }
}

}  // namespace testing_util
}  // namespace switchdyn

#define SKIP_WITHOUT_SHARED(relative) \
  if (!::switchdyn::testing_util::shared_exists(relative)) GTEST_SKIP() << "no " << (relative)
