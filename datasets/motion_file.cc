#include "datasets/motion_file.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "datasets/asf_amc.h"
#include "datasets/bvh.h"
#include "datasets/c3d.h"
#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/keypoints.h"
#include "datasets/npy.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace fs = std::filesystem;

const std::vector<std::string>& motion_file_extensions() {
  static const std::vector<std::string> extensions{".bvh", ".amc", ".c3d", ".csv", ".npy", ".h5"};
  return extensions;
}

namespace {

std::string extension_of(const std::string& path) { return lower_ascii(fs::path(path).extension().string()); }

bool accepted(const std::string& path) {
  const auto& all = motion_file_extensions();
  return std::find(all.begin(), all.end(), extension_of(path)) != all.end();
}

std::string accepted_list() {
  std::string list;
  for (const std::string& e : motion_file_extensions()) list += (list.empty() ? "" : " ") + e;
  return list;
}

Sequence read_amc_with_skeleton(const std::string& path, const LoadOptions& options, double* metres_per_unit) {
  if (options.skeleton.empty()) {
    throw InputError(path + ": an .amc motion needs its .asf skeleton (give the skeleton option, e.g. --skeleton 35.asf)");
  }
  const AsfSkeleton skeleton = read_asf(options.skeleton);
  *metres_per_unit = skeleton.metres_per_unit();
  return read_amc(path, skeleton, options.amc_frame_rate);
}

}  // namespace

namespace {

// What a file gave: its sequences, its length unit, and the tracker format when it is one.
struct ReadFile {
  std::vector<Sequence> sequences;
  double metres_per_unit = 0.0;
  const char* tracker = nullptr;  // "DeepLabCut", "anipose", "SLEAP"; null for motion capture
};

ReadFile read_file(const std::string& path, const LoadOptions& options) {
  ReadFile read;
  const std::string extension = extension_of(path);
  if (extension == ".bvh") {
    read.sequences.push_back(read_bvh(path));
  } else if (extension == ".amc") {
    read.sequences.push_back(read_amc_with_skeleton(path, options, &read.metres_per_unit));
  } else if (extension == ".c3d") {
    C3dInfo info;
    read.sequences.push_back(read_c3d(path, &info));
    read.metres_per_unit = info.metres_per_unit();
  } else if (extension == ".csv") {
    const std::string text = read_file_bytes(path);
    if (looks_like_deeplabcut_csv(text)) {
      read.sequences = parse_deeplabcut_csv(text, path, options.keypoints);
      read.tracker = keypoint_format_name(KeypointFormat::kDeepLabCut);
    } else if (looks_like_anipose_csv(text)) {
      read.sequences = parse_anipose_csv(text, path, options.keypoints);
      read.tracker = keypoint_format_name(KeypointFormat::kAnipose);
    } else {
      read.sequences.push_back(read_csv_sequence(path));
    }
  } else if (extension == ".npy") {
    read.sequences.push_back(read_npy(path));
  } else if (extension == ".h5") {
    read.sequences = read_keypoint_hdf5(path, options.keypoints);
    read.tracker = "HDF5 keypoint";
  } else if (extension == ".slp") {
    throw InputError(path + ": a SLEAP project file; export an analysis file first (SLEAP: File > Export Analysis HDF5, "
                            "or sleap-convert --format analysis) and give that .h5");
  } else {
    throw InputError(path + ": unknown motion file extension '" + fs::path(path).extension().string() + "' (expected one of " +
                     accepted_list() + ")");
  }
  if (!read.tracker && !options.keypoints.individual.empty()) {
    throw InputError(path + ": --individual is for multi-animal tracker files (DeepLabCut, SLEAP); this file holds one sequence");
  }
  return read;
}

}  // namespace

std::vector<Sequence> read_motion_sequences(const std::string& path, const LoadOptions& options, double* metres_per_unit) {
  ReadFile read = read_file(path, options);
  if (metres_per_unit) *metres_per_unit = read.metres_per_unit;
  return std::move(read.sequences);
}

Sequence read_motion_file(const std::string& path, const LoadOptions& options, double* metres_per_unit) {
  std::vector<Sequence> sequences = read_motion_sequences(path, options, metres_per_unit);
  if (sequences.size() != 1) {
    std::string names;
    for (const Sequence& s : sequences) names += (names.empty() ? "" : ", ") + s.name;
    throw InputError(path + ": holds " + std::to_string(sequences.size()) + " individuals (" + names +
                     "); choose one with --individual NAME");
  }
  return std::move(sequences.front());
}

std::vector<Sequence> load_motion_sequences(const std::string& path, const LoadOptions& options, std::vector<PreprocessReport>* reports) {
  const ReadFile read = read_file(path, options);
  std::vector<Sequence> out;
  for (const Sequence& raw : read.sequences) {
    if (read.tracker && !(raw.frame_rate > 0) && !(options.preprocess.fps > 0)) {
      throw InputError(path + ": a " + read.tracker + " file does not store the video's frame rate; give it with --fps F");
    }
    PreprocessReport report;
    out.push_back(preprocess_sequence(raw, options.preprocess, read.metres_per_unit, &report));
    if (reports) reports->push_back(report);
  }
  return out;
}

Sequence load_motion_file(const std::string& path, const LoadOptions& options, PreprocessReport* report) {
  std::vector<PreprocessReport> reports;
  std::vector<Sequence> sequences = load_motion_sequences(path, options, &reports);
  if (sequences.size() != 1) {
    std::string names;
    for (const Sequence& s : sequences) names += (names.empty() ? "" : ", ") + s.name;
    throw InputError(path + ": holds " + std::to_string(sequences.size()) + " individuals (" + names +
                     "); choose one with --individual NAME");
  }
  if (report) *report = reports.front();
  return std::move(sequences.front());
}

std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
    if (!fs::is_directory(path, ec)) {
      files.push_back(path);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file() && accepted(entry.path().string())) found.push_back(entry.path().string());
    }
    if (found.empty()) throw InputError(path + ": folder holds no motion files (" + accepted_list() + ")");
    std::sort(found.begin(), found.end());
    // DeepLabCut writes each analysis as both NAME.h5 and NAME.csv: reading both would count it twice.
    std::map<std::string, std::string> h5_of;
    for (const std::string& file : found) {
      if (extension_of(file) == ".h5") h5_of[fs::path(file).stem().string()] = fs::path(file).filename().string();
    }
    for (const std::string& file : found) {
      const auto twin = h5_of.find(fs::path(file).stem().string());
      if (extension_of(file) == ".csv" && twin != h5_of.end()) {
        throw InputError(path + ": holds both " + twin->second + " and " + fs::path(file).filename().string() +
                         " (DeepLabCut writes one analysis as both); give the files to read by name");
      }
    }
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace switchdyn
