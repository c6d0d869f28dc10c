#pragma once
// Preprocessing of a loaded motion sequence, in this order: crop, root-relative coordinates,
// heading alignment, joint/marker subset, resampling, units.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

enum class ResampleMode {
  kDecimate,      // keep one frame of each block
  kBlockAverage,  // average each block, ignoring NaNs (NaN where the block has no value)
};

struct PreprocessOptions {
  // Joints (skeletons), markers (x/y/z triplets) or channels to keep, by name. Empty: for a
  // skeleton every joint with a non-zero bone (End Sites and joints that sit on their parent
  // dropped), otherwise everything.
  std::vector<std::string> keep;
  // Positions relative to the root joint (for marker data: to the centroid of the frame's
  // observed markers); the root's own channels, then all zero, are dropped.
  bool root_relative = false;
  // Rotates each frame about the vertical axis through the root (or centroid) so the body
  // faces one way: the left-to-right vector between heading_left and heading_right, projected
  // on the floor, is turned onto the first horizontal axis.
  bool align_heading = false;
  std::string heading_left;   // empty: found by name (lhipjoint, LeftUpLeg, LFWT, ...)
  std::string heading_right;
  // Vertical axis 'x', 'y' or 'z'; 0: 'y' for skeletons (BVH/ASF convention), 'z' otherwise
  // (the C3D lab convention).
  char up_axis = 0;
  // Target frame rate. 0: the largest whole decimation factor that brings the rate to at most
  // default_max_fps (120 → 30, 175 → 29.17); negative, or equal to the file's rate: every frame.
  double fps = 0.0;
  double default_max_fps = 30.0;
  ResampleMode resample = ResampleMode::kDecimate;
  // Units: to the named unit ("m", "cm", "mm", "in"; empty keeps the file's), then times scale.
  std::string unit;
  double scale = 1.0;
  // Source frames to keep, 0-based and inclusive; last_frame < 0 means through the end.
  int first_frame = 0;
  int last_frame = -1;
};

// What preprocessing did, for the CLI to print.
struct PreprocessReport {
  int source_frames = 0;
  int output_frames = 0;
  int output_channels = 0;
  double source_rate = 0.0;
  double output_rate = 0.0;
  double step = 1.0;          // source frames per output frame
  double unit_factor = 1.0;   // what values were multiplied by
  double missing_fraction = 0.0;
  std::string BriefReport() const;
};

// `metres_per_unit` is the source's length unit (0 when unknown: naming a unit then throws).
Sequence preprocess_sequence(const Sequence& sequence, const PreprocessOptions& options, double metres_per_unit = 0.0,
                             PreprocessReport* report = nullptr);

// The output rate and step options.fps gives for a source rate (what resampling will use).
struct ResamplePlan {
  double step = 1.0;
  double rate = 0.0;
};
ResamplePlan plan_resampling(double source_rate, const PreprocessOptions& options);

// Metres per named unit ("m", "cm", "mm", "in"); 0 when unknown.
double metres_per_named_unit(const std::string& unit);

// True when columns come as "<name>_x, <name>_y, <name>_z" triplets throughout.
bool has_xyz_triplets(const std::vector<std::string>& columns);
// True when columns come as "<name>_x, <name>_y" pairs throughout (2-D keypoints).
bool has_xy_pairs(const std::vector<std::string>& columns);

}  // namespace switchdyn
