#include "datasets/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "datasets/bvh.h"
#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {

std::string PreprocessReport::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%d frames at %.4g fps -> %d frames x %d channels at %.4g fps (step %.4g), units x%.6g, %.1f%% missing",
                source_frames, source_rate, output_frames, output_channels, output_rate, step, unit_factor,
                100.0 * missing_fraction);
  return buffer;
}

double metres_per_named_unit(const std::string& unit) {
  const std::string u = lower_ascii(unit);
  if (u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters") return 1.0;
  if (u == "cm") return 1e-2;
  if (u == "mm") return 1e-3;
  if (u == "in" || u == "inch" || u == "inches") return 0.0254;
  return 0.0;
}

bool has_xyz_triplets(const std::vector<std::string>& columns) {
  if (columns.empty() || columns.size() % 3 != 0) return false;
  for (size_t c = 0; c < columns.size(); c += 3) {
    const std::string& x = columns[c];
    if (x.size() < 3 || x.compare(x.size() - 2, 2, "_x") != 0) return false;
    const std::string stem = x.substr(0, x.size() - 2);
    if (columns[c + 1] != stem + "_y" || columns[c + 2] != stem + "_z") return false;
  }
  return true;
}

bool has_xy_pairs(const std::vector<std::string>& columns) {
  if (columns.empty() || columns.size() % 2 != 0) return false;
  for (size_t c = 0; c < columns.size(); c += 2) {
    const std::string& x = columns[c];
    if (x.size() < 3 || x.compare(x.size() - 2, 2, "_x") != 0) return false;
    if (columns[c + 1] != x.substr(0, x.size() - 2) + "_y") return false;
  }
  return true;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A bone shorter than this fraction of the data's extent counts as zero (a joint that sits on
// its parent, like the CMU BVH's hip joints).
constexpr double kZeroBoneTolerance = 1e-9;

std::string triplet_name(const std::string& x_column) { return x_column.substr(0, x_column.size() - 2); }

std::vector<std::string> triplet_names(const Sequence& s) {
  std::vector<std::string> names;
  for (size_t c = 0; c < s.columns.size(); c += 3) names.push_back(triplet_name(s.columns[c]));
  return names;
}

bool is_skeleton(const Sequence& s) {
  return !s.joints.empty() && s.joints.size() == s.joint_parent.size() && s.columns.size() == 3 * s.joints.size() &&
         std::find(s.joint_parent.begin(), s.joint_parent.end(), -1) != s.joint_parent.end();
}

void crop(Sequence& s, const PreprocessOptions& o) {
  const int frames = s.num_frames();
  const int last = o.last_frame < 0 ? frames - 1 : o.last_frame;
  if (o.first_frame < 0 || o.first_frame >= frames || last < o.first_frame || last >= frames) {
    throw InputError(s.source + ": --first-frame/--last-frame: expected 0 <= first frame <= last frame < " + std::to_string(frames) + ", found first " +
                     std::to_string(o.first_frame) + ", last " + std::to_string(o.last_frame));
  }
  if (o.first_frame == 0 && last == frames - 1) return;
  s.values = s.values.middleRows(o.first_frame, last - o.first_frame + 1).eval();
}

// Per frame, the point the body is measured from: the root joint, or the centroid of the
// observed markers.
Eigen::MatrixXd frame_centres(const Sequence& s) {
  const long frames = s.values.rows();
  Eigen::MatrixXd centres(frames, 3);
  if (is_skeleton(s)) {
    const int root = static_cast<int>(std::find(s.joint_parent.begin(), s.joint_parent.end(), -1) - s.joint_parent.begin());
    return s.values.middleCols(3 * root, 3);
  }
  const long markers = s.values.cols() / 3;
  for (long f = 0; f < frames; ++f) {
    for (int k = 0; k < 3; ++k) {
      double sum = 0.0;
      long n = 0;
      for (long m = 0; m < markers; ++m) {
        const double v = s.values(f, 3 * m + k);
        if (!std::isnan(v)) sum += v, ++n;
      }
      centres(f, k) = n ? sum / n : kNaN;
    }
  }
  return centres;
}

void require_triplets(const Sequence& s, const std::string& what) {
  if (!has_xyz_triplets(s.columns)) {
    throw InputError(s.source + ": " + what + " needs x/y/z position triplets (columns <name>_x,<name>_y,<name>_z)");
  }
}

int up_axis_index(const Sequence& s, const PreprocessOptions& o) {
  const char axis = o.up_axis ? o.up_axis : (is_skeleton(s) ? 'y' : 'z');
  if (axis == 'x' || axis == 'X') return 0;
  if (axis == 'y' || axis == 'Y') return 1;
  if (axis == 'z' || axis == 'Z') return 2;
  throw InputError(std::string("up axis: expected x, y or z, found '") + axis + "'");
}

// Index of the triplet named by `wanted`, or of the first of `candidates` present (case-blind).
int find_triplet(const std::vector<std::string>& names, const std::string& wanted, const std::vector<std::string>& candidates,
                 const std::string& source, const std::string& option) {
  const std::vector<std::string> tried = wanted.empty() ? candidates : std::vector<std::string>{wanted};
  for (const std::string& name : tried) {
    for (size_t k = 0; k < names.size(); ++k) {
      if (lower_ascii(names[k]) == lower_ascii(name)) return static_cast<int>(k);
    }
  }
  throw InputError(source + ": heading alignment: expected a joint or marker named " +
                   (wanted.empty() ? "like " + candidates.front() : "'" + wanted + "'") + ", found none (set " + option + ")");
}

void align_heading(Sequence& s, const PreprocessOptions& o, const Eigen::MatrixXd& centres) {
  require_triplets(s, "heading alignment");
  const std::vector<std::string> names = triplet_names(s);
  const int left = find_triplet(names, o.heading_left, {"lhipjoint", "LeftUpLeg", "LHipJoint", "LeftHip", "LFWT", "LASI"}, s.source, "heading_left");
  const int right = find_triplet(names, o.heading_right, {"rhipjoint", "RightUpLeg", "RHipJoint", "RightHip", "RFWT", "RASI"}, s.source, "heading_right");
  const int up = up_axis_index(s, o);
  const int a = (up + 1) % 3;  // rotation about `up` turns axis a towards axis b
  const int b = (up + 2) % 3;
  double angle = 0.0;
  for (long f = 0; f < s.values.rows(); ++f) {
    const double da = s.values(f, 3 * right + a) - s.values(f, 3 * left + a);
    const double db = s.values(f, 3 * right + b) - s.values(f, 3 * left + b);
    if (std::isfinite(da) && std::isfinite(db) && (da != 0 || db != 0)) angle = std::atan2(db, da);  // else: keep the last
    const double c = std::cos(-angle);
    const double sn = std::sin(-angle);
    for (long m = 0; m < s.values.cols() / 3; ++m) {
      const double pa = s.values(f, 3 * m + a) - centres(f, a);
      const double pb = s.values(f, 3 * m + b) - centres(f, b);
      s.values(f, 3 * m + a) = centres(f, a) + c * pa - sn * pb;
      s.values(f, 3 * m + b) = centres(f, b) + sn * pa + c * pb;
    }
  }
}

void subtract_centres(Sequence& s, const Eigen::MatrixXd& centres) {
  require_triplets(s, "root-relative coordinates");
  for (long m = 0; m < s.values.cols() / 3; ++m) s.values.middleCols(3 * m, 3) -= centres;
}

double data_extent(const Sequence& s) {
  double extent = 0.0;
  for (long i = 0; i < s.values.size(); ++i) {
    const double v = s.values.data()[i];
    if (std::isfinite(v)) extent = std::max(extent, std::abs(v));
  }
  return std::max(extent, 1.0);
}

// True when joint j sits on its parent in the first frame where both are observed.
bool has_zero_bone(const Sequence& s, int j, double tolerance) {
  const int p = s.joint_parent[j];
  if (p < 0) return false;
  for (long f = 0; f < s.values.rows(); ++f) {
    const Eigen::Vector3d bone = s.values.row(f).segment<3>(3 * j) - s.values.row(f).segment<3>(3 * p);
    if (bone.allFinite()) return bone.norm() <= tolerance;
  }
  return false;
}

bool is_end_site(const std::string& name) {
  const std::string suffix = kEndSiteSuffix;
  const size_t at = name.rfind(suffix);
  return at != std::string::npos && at + suffix.size() <= name.size() &&
         name.find_first_not_of("0123456789", at + suffix.size()) == std::string::npos;
}

std::vector<bool> default_joints(const Sequence& s, int dropped_root) {
  std::vector<bool> keep(s.joints.size(), true);
  const double tolerance = kZeroBoneTolerance * data_extent(s);
  std::vector<bool> has_child(s.joints.size(), false);
  for (int p : s.joint_parent) {
    if (p >= 0) has_child[p] = true;
  }
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const bool end_site = !has_child[j] && is_end_site(s.joints[j]);
    keep[j] = static_cast<int>(j) != dropped_root && !end_site && !has_zero_bone(s, static_cast<int>(j), tolerance);
  }
  return keep;
}

std::vector<bool> named_units(const std::vector<std::string>& names, const std::vector<std::string>& wanted, const std::string& source) {
  std::map<std::string, size_t> index;
  for (size_t k = 0; k < names.size(); ++k) index[names[k]] = k;
  std::vector<bool> keep(names.size(), false);
  for (const std::string& name : wanted) {
    const auto found = index.find(name);
    if (found == index.end()) {
      std::string available;
      for (size_t k = 0; k < names.size() && k < 12; ++k) available += (k ? ", " : "") + names[k];
      if (names.size() > 12) available += ", ...";
      throw InputError(source + ": --joints: expected a joint, marker or channel name, found '" + name + "' (the file has " + available + ")");
    }
    keep[found->second] = true;
  }
  return keep;
}

// Nearest kept ancestor of each kept joint, renumbered among the kept joints.
std::vector<int> kept_parents(const Sequence& s, const std::vector<bool>& keep, const std::vector<int>& new_index) {
  std::vector<int> parents;
  for (size_t j = 0; j < keep.size(); ++j) {
    if (!keep[j]) continue;
    int p = s.joint_parent[j];
    while (p >= 0 && !keep[p]) p = s.joint_parent[p];
    parents.push_back(p >= 0 ? new_index[p] : -1);
  }
  return parents;
}

void select_units(Sequence& s, const PreprocessOptions& o, int dropped_root) {
  const bool triplets = has_xyz_triplets(s.columns);
  const bool pairs = !triplets && has_xy_pairs(s.columns);  // 2-D keypoints: a point is <name>_x,<name>_y
  const bool skeleton = is_skeleton(s);
  const int width = triplets ? 3 : pairs ? 2 : 1;
  std::vector<std::string> units;
  for (size_t c = 0; c < s.columns.size(); c += width) units.push_back(width > 1 ? triplet_name(s.columns[c]) : s.columns[c]);
  std::vector<bool> keep;
  if (!o.keep.empty()) {
    keep = named_units(units, o.keep, s.source);
    if (dropped_root >= 0) keep[dropped_root] = false;
  } else if (skeleton) {
    keep = default_joints(s, dropped_root);
  } else {
    keep.assign(units.size(), true);
  }
  if (std::find(keep.begin(), keep.end(), true) == keep.end()) throw InputError(s.source + ": no channels left to keep");
  std::vector<int> columns;
  std::vector<int> new_index(keep.size(), -1);
  int kept = 0;
  for (size_t u = 0; u < keep.size(); ++u) {
    if (!keep[u]) continue;
    new_index[u] = kept++;
    for (int k = 0; k < width; ++k) columns.push_back(static_cast<int>(u) * width + k);
  }
  if (skeleton) {
    std::vector<std::string> joints;
    for (size_t j = 0; j < keep.size(); ++j) {
      if (keep[j]) joints.push_back(s.joints[j]);
    }
    s.joint_parent = kept_parents(s, keep, new_index);
    s.joints = joints;
  }
  std::vector<std::string> names;
  for (int c : columns) names.push_back(s.columns[c]);
  s.columns = names;
  s.values = s.values(Eigen::all, columns).eval();
}

// Frames floor(i * step) .. floor((i + 1) * step) - 1 of the source make output frame i.
long block_start(long i, double step) { return static_cast<long>(std::floor(i * step + 1e-9)); }

void resample(Sequence& s, const ResamplePlan& plan, ResampleMode mode) {
  if (plan.step == 1.0) {
    s.frame_rate = plan.rate;  // the same, or the rate given to a file that stores none
    return;
  }
  const long frames = s.values.rows();
  long out_frames = 0;
  while (block_start(out_frames, plan.step) < frames) ++out_frames;
  RowMatrix out(out_frames, s.values.cols());
  for (long i = 0; i < out_frames; ++i) {
    const long begin = block_start(i, plan.step);
    if (mode == ResampleMode::kDecimate) {
      out.row(i) = s.values.row(begin);
      continue;
    }
    const long end = std::min(frames, std::max(begin + 1, block_start(i + 1, plan.step)));
    const auto block = s.values.middleRows(begin, end - begin).array();
    const Eigen::ArrayXXd observed = block.isNaN().select(0.0, Eigen::ArrayXXd::Ones(block.rows(), block.cols()));
    const Eigen::ArrayXd counts = observed.colwise().sum().transpose();
    const Eigen::ArrayXd sums = block.isNaN().select(0.0, block).colwise().sum().transpose();
    out.row(i) = (counts > 0).select(sums / counts.max(1.0), kNaN).transpose();
  }
  s.values = out;
  s.frame_rate = plan.rate;
}

double unit_factor(const Sequence& s, const PreprocessOptions& o, double metres_per_unit) {
  double factor = o.scale;
  if (!std::isfinite(factor) || factor == 0) throw InputError("--scale: expected a finite non-zero factor, found " + std::to_string(o.scale));
  if (o.unit.empty()) return factor;
  const double target = metres_per_named_unit(o.unit);
  if (target == 0) throw InputError("--unit: expected m, cm, mm or in, found '" + o.unit + "'");
  if (metres_per_unit <= 0) {
    throw InputError(s.source + ": --unit: the file does not say its length unit, so it cannot be converted to " + o.unit +
                     " (give a scale factor instead)");
  }
  return factor * metres_per_unit / target;
}

}  // namespace

ResamplePlan plan_resampling(double source_rate, const PreprocessOptions& options) {
  ResamplePlan plan{1.0, source_rate};
  if (options.fps < 0 || (options.fps == 0 && source_rate <= 0)) return plan;
  if (options.fps == 0) {
    // Largest whole factor reaching at most default_max_fps: ceil, with slack for rates such as 120.000001.
    const double factor = std::max(1.0, std::ceil(source_rate / options.default_max_fps - 1e-6));
    return {factor, source_rate / factor};
  }
  // A file that stores no rate (CSV, NPY) is taken to be at the rate given, not resampled.
  if (source_rate <= 0) return {1.0, options.fps};
  if (!std::isfinite(options.fps) || options.fps > source_rate * (1 + 1e-9)) {
    throw InputError("--fps: expected at most the file's rate (" + std::to_string(source_rate) + "), found " + std::to_string(options.fps));
  }
  const double step = source_rate / options.fps;
  if (std::abs(step - 1.0) < 1e-9) return plan;
  return {step, options.fps};
}

Sequence preprocess_sequence(const Sequence& input, const PreprocessOptions& options, double metres_per_unit, PreprocessReport* report) {
  Sequence s = input;
  const int source_frames = s.num_frames();
  if (source_frames == 0) throw InputError(s.source + ": no frames to preprocess");
  ResamplePlan plan{1.0, s.frame_rate};
  try {
    plan = plan_resampling(s.frame_rate, options);
  } catch (const InputError& e) {
    throw InputError(s.source + ": " + e.what());  // which file lacks the rate
  }
  const double factor = unit_factor(s, options, metres_per_unit);
  crop(s, options);
  int dropped_root = -1;
  if (options.align_heading || options.root_relative) {
    const Eigen::MatrixXd centres = frame_centres(s);
    if (options.align_heading) align_heading(s, options, centres);
    if (options.root_relative) {
      subtract_centres(s, centres);
      if (is_skeleton(s)) dropped_root = static_cast<int>(std::find(s.joint_parent.begin(), s.joint_parent.end(), -1) - s.joint_parent.begin());
    }
  }
  select_units(s, options, dropped_root);
  resample(s, plan, options.resample);
  if (factor != 1.0) s.values *= factor;
  if (report) {
    report->source_frames = source_frames;
    report->output_frames = s.num_frames();
    report->output_channels = s.num_channels();
    report->source_rate = input.frame_rate;
    report->output_rate = s.frame_rate;
    report->step = plan.step;
    report->unit_factor = factor;
    report->missing_fraction = missing_fraction(s);
  }
  return s;
}

}  // namespace switchdyn
