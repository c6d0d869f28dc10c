#include "datasets/motion_file.h"

#include <algorithm>
#include <filesystem>

#include "datasets/asf_amc.h"
#include "datasets/bvh.h"
#include "datasets/c3d.h"
#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/npy.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace fs = std::filesystem;

const std::vector<std::string>& motion_file_extensions() {
  static const std::vector<std::string> extensions{".bvh", ".amc", ".c3d", ".csv", ".npy"};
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

Sequence read_motion_file(const std::string& path, const LoadOptions& options, double* metres_per_unit) {
  double unit = 0.0;
  Sequence sequence;
  const std::string extension = extension_of(path);
  if (extension == ".bvh") {
    sequence = read_bvh(path);
  } else if (extension == ".amc") {
    sequence = read_amc_with_skeleton(path, options, &unit);
  } else if (extension == ".c3d") {
    C3dInfo info;
    sequence = read_c3d(path, &info);
    unit = info.metres_per_unit();
  } else if (extension == ".csv") {
    sequence = read_csv_sequence(path);
  } else if (extension == ".npy") {
    sequence = read_npy(path);
  } else {
    throw InputError(path + ": unknown motion file extension '" + fs::path(path).extension().string() + "' (expected one of " +
                     accepted_list() + ")");
  }
  if (metres_per_unit) *metres_per_unit = unit;
  return sequence;
}

Sequence load_motion_file(const std::string& path, const LoadOptions& options, PreprocessReport* report) {
  double metres_per_unit = 0.0;
  const Sequence raw = read_motion_file(path, options, &metres_per_unit);
  return preprocess_sequence(raw, options.preprocess, metres_per_unit, report);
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
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace switchdyn
