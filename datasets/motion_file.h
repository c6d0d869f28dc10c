#pragma once
// One entry point for every motion format: dispatch on the extension, read, preprocess.

#include <string>
#include <vector>

#include "datasets/keypoints.h"
#include "datasets/preprocess.h"
#include "datasets/sequence.h"

namespace switchdyn {

struct LoadOptions {
  std::string skeleton;                 // ASF file, required for .amc
  double amc_frame_rate = 120.0;        // AMC files do not store their rate (CMU: 120 fps)
  KeypointOptions keypoints;            // DeepLabCut, SLEAP, anipose: confidence mask, individual
  PreprocessOptions preprocess;
};

// The extensions load_motion_file accepts: .bvh .amc .c3d .csv .npy .h5 (compared case-blind).
// A .csv is a DeepLabCut or anipose file when its header says so (keypoints.h), else a plain
// table; a .h5 is a SLEAP analysis file or a DeepLabCut table.
const std::vector<std::string>& motion_file_extensions();

// Reads a motion file of one sequence without preprocessing; `metres_per_unit` (when not null) receives the
// file's length unit in metres, 0 when the format does not say (BVH, CSV, NPY).
Sequence read_motion_file(const std::string& path, const LoadOptions& options, double* metres_per_unit = nullptr);

// Every sequence of a motion file without preprocessing: one, or one per individual of a
// multi-animal tracker file (KeypointOptions::individual picks one).
std::vector<Sequence> read_motion_sequences(const std::string& path, const LoadOptions& options, double* metres_per_unit = nullptr);

// Reads and preprocesses every sequence of the file; `reports` (when not null) gets one per
// sequence. A tracker file stores no frame rate: without options.preprocess.fps > 0 it is an
// InputError that asks for --fps.
std::vector<Sequence> load_motion_sequences(const std::string& path, const LoadOptions& options,
                                            std::vector<PreprocessReport>* reports = nullptr);

// Reads and preprocesses a file of one sequence (a multi-animal file needs
// KeypointOptions::individual); `report` (when not null) says what preprocessing did, e.g. the
// frame rate it chose.
Sequence load_motion_file(const std::string& path, const LoadOptions& options, PreprocessReport* report = nullptr);

// Expands PATHs: a file is taken as it is, a folder gives its files with an accepted
// extension, in name order.
std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths);

}  // namespace switchdyn
