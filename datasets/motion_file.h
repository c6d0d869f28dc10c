#pragma once
// One entry point for every motion format: dispatch on the extension, read, preprocess.

#include <string>
#include <vector>

#include "datasets/preprocess.h"
#include "datasets/sequence.h"

namespace switchdyn {

struct LoadOptions {
  std::string skeleton;                 // ASF file, required for .amc
  double amc_frame_rate = 120.0;        // AMC files do not store their rate (CMU: 120 fps)
  PreprocessOptions preprocess;
};

// The extensions load_motion_file accepts: .bvh .amc .c3d .csv .npy (compared case-blind).
const std::vector<std::string>& motion_file_extensions();

// Reads a motion file without preprocessing; `metres_per_unit` (when not null) receives the
// file's length unit in metres, 0 when the format does not say (BVH, CSV, NPY).
Sequence read_motion_file(const std::string& path, const LoadOptions& options, double* metres_per_unit = nullptr);

// Reads and preprocesses; `report` (when not null) says what preprocessing did, e.g. the
// frame rate it chose.
Sequence load_motion_file(const std::string& path, const LoadOptions& options, PreprocessReport* report = nullptr);

// Expands PATHs: a file is taken as it is, a folder gives its files with an accepted
// extension, in name order.
std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths);

}  // namespace switchdyn
