#include "tools/data_options.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "datasets/errors.h"

namespace switchdyn {

const std::set<std::string>& data_valued_options() {
  static const std::set<std::string> options = {"--data", "--skeleton", "--joints", "--up-axis", "--fps", "--resample",
                                                "--unit", "--scale", "--first-frame", "--last-frame", "--amc-fps",
                                                "--min-confidence", "--individual",
                                                "--hide", "--hide-gap", "--hide-gap-frames", "--hide-seed"};
  return options;
}

const std::set<std::string>& data_flag_options() {
  static const std::set<std::string> flags = {"--root-relative", "--align-heading"};
  return flags;
}

std::set<std::string> with_data_options(std::set<std::string> own) {
  own.insert(data_valued_options().begin(), data_valued_options().end());
  return own;
}

std::set<std::string> with_data_flags(std::set<std::string> own) {
  own.insert(data_flag_options().begin(), data_flag_options().end());
  return own;
}

const char* const kDataOptionsUsage = R"(data options (fit, infer, convert):
  --data PATH...          .bvh .amc .c3d .csv .npy .h5 files, or folders of them (docs/formats.md);
                          DeepLabCut and anipose CSVs are told from plain ones by their header
  --skeleton ASF          the skeleton of .amc files
  --joints A,B,...        joints/markers/channels to keep (default: every joint with a bone)
  --root-relative         positions relative to the root (markers: to their centroid)
  --align-heading         rotate each frame so the body faces one way
  --up-axis x|y|z         vertical axis (default y for skeletons, z for markers)
  --fps F                 resample to F frames per second (default: <= 30 fps, printed); for
                          files that store no rate (.csv, .npy, tracker files), their rate
                          (required for DeepLabCut, SLEAP and anipose files)
  --min-confidence C      tracker points below confidence C are missing (default per format:
                          DeepLabCut likelihood 0.6, SLEAP score 0, anipose score 0)
  --individual NAME       of a multi-animal file, read only this individual (default: each
                          individual is its own sequence, named FILE_NAME)
  --resample decimate|average
  --unit m|cm|mm|in       convert lengths; --scale S multiplies after
  --first-frame N --last-frame N   crop (source frames, inclusive)
  --amc-fps F             frame rate of .amc files (default 120)
  --hide F                hide a fraction F of the observed entries as whole-marker gaps
  --hide-gap A,B          gap lengths in seconds, uniform in [A, B] (default 0.1,1)
  --hide-gap-frames A,B   gap lengths in frames (for data without a frame rate)
  --hide-seed N           seed of the hidden gaps (default 0)
)";

namespace {

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// "A,B" as two numbers, each in [min, max], A <= B.
std::pair<double, double> number_pair(const Arguments& a, const std::string& name, double min, double max) {
  const std::vector<std::string> parts = split_commas(a.text(name));
  if (parts.size() != 2) throw UsageError(name + ": expected two numbers A,B, got '" + a.text(name) + "'");
  double values[2];
  for (int i = 0; i < 2; ++i) {
    char* end = nullptr;
    values[i] = std::strtod(parts[i].c_str(), &end);
    if (*end != '\0' || !std::isfinite(values[i]) || values[i] < min || values[i] > max) {
      throw UsageError(name + ": '" + parts[i] + "' is not a number in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
  }
  if (values[0] > values[1]) throw UsageError(name + ": the first number must not exceed the second");
  return {values[0], values[1]};
}

HideOptions hide_options_for(const Arguments& a, const Sequence& s, uint64_t index) {
  HideOptions h;
  h.fraction = a.number_or("--hide", 0.1, 0.0, 0.95);
  h.seed = static_cast<uint64_t>(a.integer_or("--hide-seed", 0, 0, 1L << 62)) + index;
  if (a.has("--hide-gap-frames")) {
    const auto [lo, hi] = number_pair(a, "--hide-gap-frames", 1, 1e7);
    h.min_length = static_cast<int>(lo);
    h.max_length = static_cast<int>(hi);
    return h;
  }
  const auto [lo, hi] = a.has("--hide-gap") ? number_pair(a, "--hide-gap", 0, 1e5) : std::pair<double, double>{0.1, 1.0};
  if (!(s.frame_rate > 0)) {
    throw UsageError((s.source.empty() ? s.name : s.source) +
                     ": has no frame rate, so --hide-gap (seconds) cannot be used; give --hide-gap-frames A,B");
  }
  h.min_length = std::max(1, static_cast<int>(std::lround(lo * s.frame_rate)));
  h.max_length = std::max(h.min_length, static_cast<int>(std::lround(hi * s.frame_rate)));
  return h;
}

}  // namespace

HiddenSequence hide_with_options(const Arguments& args, const Sequence& sequence, uint64_t index) {
  return hide_entries(sequence, hide_options_for(args, sequence, index));
}

LoadOptions load_options_from(const Arguments& a, double default_fps) {
  LoadOptions o;
  o.skeleton = a.text_or("--skeleton", "");
  std::error_code ec;
  if (!o.skeleton.empty() && !std::filesystem::is_regular_file(o.skeleton, ec)) {
    throw InputError("--skeleton: " + o.skeleton + ": no such file");
  }
  o.amc_frame_rate = a.number_or("--amc-fps", o.amc_frame_rate, 1e-3, 1e6);
  o.keypoints.min_confidence = a.number_or("--min-confidence", -1.0, 0.0, 1e9);
  o.keypoints.individual = a.text_or("--individual", "");
  PreprocessOptions& p = o.preprocess;
  if (a.has("--joints")) p.keep = split_commas(a.text("--joints"));
  p.root_relative = a.has("--root-relative");
  p.align_heading = a.has("--align-heading");
  if (a.has("--up-axis")) {
    const std::string axis = a.text("--up-axis");
    if (axis != "x" && axis != "y" && axis != "z") throw UsageError("--up-axis: expected x, y or z, got '" + axis + "'");
    p.up_axis = axis[0];
  }
  p.fps = a.number_or("--fps", default_fps, 1e-6, 1e7);
  if (a.has("--resample")) {
    const std::string mode = a.text("--resample");
    if (mode == "decimate") p.resample = ResampleMode::kDecimate;
    else if (mode == "average") p.resample = ResampleMode::kBlockAverage;
    else throw UsageError("--resample: expected decimate or average, got '" + mode + "'");
  }
  p.unit = a.text_or("--unit", "");
  p.scale = a.number_or("--scale", 1.0, 1e-12, 1e12);
  p.first_frame = static_cast<int>(a.integer_or("--first-frame", 0, 0, 1L << 30));
  p.last_frame = static_cast<int>(a.integer_or("--last-frame", -1, -1, 1L << 30));
  if (p.last_frame >= 0 && p.last_frame < p.first_frame) throw UsageError("--last-frame must not be before --first-frame");
  return o;
}

LoadedData load_data(const Arguments& a, double default_fps) {
  if (!a.has("--data")) throw UsageError("missing required option --data");
  const LoadOptions options = load_options_from(a, default_fps);
  LoadedData data;
  std::map<std::string, std::string> files;  // canonical path -> as given
  for (const std::string& path : expand_motion_paths(a.list("--data"))) {
    std::error_code ec;
    const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
    const auto [it, fresh] = files.emplace(ec ? path : canonical, path);
    if (!fresh) throw InputError("--data: " + path + " is the same file as " + it->second + "; give each file once");
    std::vector<PreprocessReport> reports;
    std::vector<Sequence> sequences = load_motion_sequences(path, options, &reports);
    for (size_t k = 0; k < sequences.size(); ++k) {
      const std::string what = sequences.size() > 1 ? path + " (" + sequences[k].name + ")" : path;
      if (reports[k].source_rate > 0) std::fprintf(stderr, "%s: %s\n", what.c_str(), reports[k].BriefReport().c_str());
      data.sequences.push_back(std::move(sequences[k]));
    }
  }
  data.originals = data.sequences;
  if (a.has("--hide")) {
    for (size_t n = 0; n < data.sequences.size(); ++n) {
      HiddenSequence hidden = hide_with_options(a, data.originals[n], n);
      std::fprintf(stderr, "%s: hid %ld of %ld observed entries (%.1f%%)\n", data.originals[n].name.c_str(),
                   hidden.num_hidden, hidden.num_observed, 100 * hidden.hidden_fraction());
      data.sequences[n] = std::move(hidden.sequence);
      data.hidden.push_back(std::move(hidden.mask));
    }
  }
  return data;
}

void require_distinct_names(const LoadedData& data) {
  std::map<std::string, std::string> seen;
  for (const Sequence& s : data.sequences) {
    const auto [it, fresh] = seen.emplace(s.name, s.source);
    if (!fresh) {
      throw InputError("--data: " + s.source + " and " + it->second + " are both named '" + s.name +
                       "', and outputs are written per name (DIR/NAME/); rename one");
    }
  }
}

}  // namespace switchdyn
