#pragma once
// A motion sequence as the model sees it: T frames of D channels, NaN where a value is missing.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace switchdyn {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Sequence {
  std::string name;                  // file stem, used to name outputs
  std::vector<std::string> columns;  // one name per channel, e.g. "lknee_x"
  RowMatrix values;                  // T x D; NaN marks a missing entry
  double frame_rate = 0.0;           // frames per second; 0 when unknown
  std::string source;                // path it was read from ("" when generated)
  // Skeleton, when the channels are 3-D joint positions (BVH, ASF/AMC): joint j owns channels
  // 3j..3j+2 and joint_parent[j] is the index of its parent joint (-1 for a root). Empty for
  // marker data (C3D) and plain tables.
  std::vector<std::string> joints;
  std::vector<int> joint_parent;
  // 2-D keypoints in image pixels (DeepLabCut, SLEAP): y grows downwards, as the viewer draws them.
  bool image_coordinates = false;

  int num_frames() const { return static_cast<int>(values.rows()); }
  int num_channels() const { return static_cast<int>(values.cols()); }
};

// Fraction of entries that are missing (NaN).
double missing_fraction(const Sequence& sequence);

// Frames [begin, end) of a sequence as a sequence of its own, named name + suffix.
Sequence frames_of(const Sequence& sequence, int begin, int end, const std::string& suffix);

// The parts one after another, as one sequence named `name` (the first part's columns, frame
// rate and skeleton). InputError when a part's columns or frame rate differ from the first's.
Sequence concatenated(const std::vector<Sequence>& parts, const std::string& name);

}  // namespace switchdyn
