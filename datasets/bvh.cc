#include "datasets/bvh.h"

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>

#include "datasets/errors.h"
#include "datasets/rotation.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

// A channel moves one coordinate: a translation along, or a rotation about, an axis.
struct BvhChannel {
  bool rotation = false;
  int axis = 0;
};

struct BvhJoint {
  std::string name;
  int parent = -1;
  bool end_site = false;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<BvhChannel> channels;
};

// Frame rates are written as a rounded frame time (".0083333"); snapping keeps 120 fps at 120
// rather than 120.0048, which would change the default decimation factor.
constexpr double kRateSnapTolerance = 1e-4;

double snap_frame_rate(double rate) {
  const double whole = std::round(rate);
  return whole > 0 && std::abs(rate - whole) <= kRateSnapTolerance * rate ? whole : rate;
}

// Walks the words of the file one at a time, remembering the line each came from, so the
// hierarchy can be parsed regardless of how it is laid out on lines.
class WordCursor {
 public:
  WordCursor(const std::vector<TextLine>& lines, const std::string& file) : lines_(lines), file_(file) {}

  bool at_end() {
    while (word_ >= words_.size()) {
      if (next_line_ >= lines_.size()) return true;
      current_line_ = next_line_++;
      words_ = split_words(lines_[current_line_].text);
      word_ = 0;
    }
    return false;
  }

  std::string_view next(const std::string& expected) {
    if (at_end()) {
      const long last = lines_.empty() ? 0 : lines_.back().number;
      throw InputError(located(file_, last, "expected " + expected + ", found the end of the file"));
    }
    return words_[word_++];
  }

  void expect(std::string_view keyword, const std::string& context) {
    const std::string_view word = next("'" + std::string(keyword) + "'" + context);
    if (lower_ascii(word) != lower_ascii(keyword)) fail("'" + std::string(keyword) + "'" + context, word);
  }

  double number(const std::string& what) {
    const std::string_view word = next(what);
    return expect_number(word, file_, line_number(), what);
  }

  long count(const std::string& what, long max_value) {
    const double value = number(what);
    if (value < 0 || value != std::floor(value) || value > static_cast<double>(max_value)) {
      throw InputError(located(file_, line_number(), "expected " + what + " (a whole number from 0 to " +
                                                         std::to_string(max_value) + "), found " + format(value)));
    }
    return static_cast<long>(value);
  }

  [[noreturn]] void fail(const std::string& expected, std::string_view found) const {
    throw InputError(located(file_, line_number(), "expected " + expected + ", found '" + std::string(found) + "'"));
  }

  long line_number() const {
    if (current_line_ < lines_.size()) return lines_[current_line_].number;
    return lines_.empty() ? 0 : lines_.back().number;
  }
  // Index of the first line after the one the last word came from.
  size_t next_line_index() const { return current_line_ + 1; }

 private:
  static std::string format(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
  }

  const std::vector<TextLine>& lines_;
  const std::string& file_;
  size_t next_line_ = 0;                 // index of the next line to split into words
  size_t current_line_ = static_cast<size_t>(-1);  // index of the line the last word came from
  std::vector<std::string_view> words_;
  size_t word_ = 0;
};

BvhChannel parse_channel(WordCursor& cursor) {
  const std::string word = lower_ascii(cursor.next("a channel name"));
  const bool rotation = word.size() == 9 && word.compare(1, 8, "rotation") == 0;
  const bool position = word.size() == 9 && word.compare(1, 8, "position") == 0;
  const int axis = word.empty() ? -1 : axis_index(word[0]);
  if ((!rotation && !position) || axis < 0) cursor.fail("a channel name such as Xposition or Zrotation", word);
  return {rotation, axis};
}

constexpr long kMaxChannelsPerJoint = 64;

class HierarchyParser {
 public:
  HierarchyParser(WordCursor& cursor, const std::string& file) : cursor_(cursor), file_(file) {}

  std::vector<BvhJoint> parse() {
    cursor_.expect("HIERARCHY", " at the start of the file");
    std::string_view word = cursor_.next("'ROOT'");
    while (lower_ascii(word) == "root") {
      parse_tree();
      word = cursor_.next("'ROOT' or 'MOTION'");
    }
    if (joints_.empty()) cursor_.fail("'ROOT'", word);
    if (lower_ascii(word) != "motion") cursor_.fail("'ROOT' or 'MOTION'", word);
    return joints_;
  }

 private:
  // One ROOT and everything below it; a stack rather than recursion, so a deeply nested (or
  // malicious) file cannot overflow the call stack.
  void parse_tree() {
    std::vector<int> open;
    open.push_back(add_joint(std::string(cursor_.next("a root name")), -1, false));
    cursor_.expect("{", " after the root name");
    while (!open.empty()) {
      const std::string_view word = cursor_.next("OFFSET, CHANNELS, JOINT, End Site or '}'");
      const std::string keyword = lower_ascii(word);
      BvhJoint& joint = joints_[open.back()];
      if (keyword == "offset") {
        for (int axis = 0; axis < 3; ++axis) joint.offset[axis] = cursor_.number("an OFFSET coordinate");
      } else if (keyword == "channels" && !joint.end_site) {
        const long n = cursor_.count("the channel count", kMaxChannelsPerJoint);
        joint.channels.clear();
        for (long c = 0; c < n; ++c) joint.channels.push_back(parse_channel(cursor_));
      } else if (keyword == "joint" && !joint.end_site) {
        const int parent = open.back();
        open.push_back(add_joint(std::string(cursor_.next("a joint name")), parent, false));
        cursor_.expect("{", " after the joint name");
      } else if (keyword == "end" && !joint.end_site) {
        cursor_.expect("Site", " after 'End'");
        const int parent = open.back();
        open.push_back(add_joint(end_site_name(parent), parent, true));
        cursor_.expect("{", " after 'End Site'");
      } else if (keyword == "}") {
        open.pop_back();
      } else {
        cursor_.fail(joint.end_site ? "OFFSET or '}' inside an End Site" : "OFFSET, CHANNELS, JOINT, End Site or '}'",
                     word);
      }
    }
  }

  std::string end_site_name(int parent) const {
    const std::string base = joints_[parent].name + kEndSiteSuffix;
    std::string name = base;
    for (int k = 2; names_.count(name); ++k) name = base + std::to_string(k);
    return name;
  }

  int add_joint(const std::string& name, int parent, bool end_site) {
    if (!names_.insert(name).second) {
      throw InputError(located(file_, cursor_.line_number(), "joint name '" + name + "' appears twice"));
    }
    BvhJoint joint;
    joint.name = name;
    joint.parent = parent;
    joint.end_site = end_site;
    joints_.push_back(joint);
    return static_cast<int>(joints_.size()) - 1;
  }

  WordCursor& cursor_;
  const std::string& file_;
  std::vector<BvhJoint> joints_;
  std::set<std::string> names_;
};

struct MotionHeader {
  long frames = 0;
  double frame_time = 0.0;
  long frames_line = 0;
  size_t first_data_line = 0;
};

constexpr long kMaxFrames = 100000000;

MotionHeader parse_motion_header(WordCursor& cursor, const std::string& file) {
  MotionHeader header;
  cursor.expect("Frames:", " after MOTION");
  header.frames = cursor.count("the frame count", kMaxFrames);
  header.frames_line = cursor.line_number();
  cursor.expect("Frame", " (the 'Frame Time:' line)");
  cursor.expect("Time:", " after 'Frame'");
  header.frame_time = cursor.number("the frame time in seconds");
  if (header.frame_time < 0) {
    throw InputError(located(file, cursor.line_number(), "expected a frame time >= 0 seconds"));
  }
  header.first_data_line = cursor.next_line_index();
  return header;
}

// Forward kinematics of one frame: `channels` holds the frame's values in file order.
void pose_frame(const std::vector<BvhJoint>& joints, const double* channels, double* positions,
                std::vector<Eigen::Matrix3d>& world_rotation) {
  for (size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& joint = joints[j];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    for (const BvhChannel& channel : joint.channels) {
      const double value = *channels++;
      if (channel.rotation) {
        rotation = rotation * axis_rotation(channel.axis, value * kDegreesToRadians);
      } else {
        translation[channel.axis] = value;
      }
    }
    Eigen::Map<Eigen::Vector3d> position(positions + 3 * j);
    if (joint.parent < 0) {
      position = translation;
      world_rotation[j] = rotation;
    } else {
      position = Eigen::Map<const Eigen::Vector3d>(positions + 3 * joint.parent) + world_rotation[joint.parent] * translation;
      world_rotation[j] = world_rotation[joint.parent] * rotation;
    }
  }
}

std::vector<const TextLine*> frame_lines(const std::vector<TextLine>& lines, const MotionHeader& header,
                                         const std::string& file) {
  std::vector<const TextLine*> rows;
  for (size_t i = header.first_data_line; i < lines.size(); ++i) {
    if (!trim_view(lines[i].text).empty()) rows.push_back(&lines[i]);
  }
  if (static_cast<long>(rows.size()) != header.frames) {
    const long where = rows.size() > static_cast<size_t>(header.frames) ? rows[header.frames]->number
                                                                         : (lines.empty() ? 0 : lines.back().number);
    throw InputError(located(file, where, "expected " + std::to_string(header.frames) + " frames (as line " +
                                              std::to_string(header.frames_line) + " says), found " +
                                              std::to_string(rows.size()) + " frame lines"));
  }
  return rows;
}

}  // namespace

Sequence parse_bvh(const std::string& text, const std::string& file) {
  const std::vector<TextLine> lines = split_text_lines(text);
  WordCursor cursor(lines, file);
  const std::vector<BvhJoint> joints = HierarchyParser(cursor, file).parse();
  const MotionHeader header = parse_motion_header(cursor, file);
  const std::vector<const TextLine*> rows = frame_lines(lines, header, file);

  size_t num_channels = 0;
  Sequence sequence;
  for (const BvhJoint& joint : joints) {
    num_channels += joint.channels.size();
    sequence.joints.push_back(joint.name);
    sequence.joint_parent.push_back(joint.parent);
    for (const char* axis : {"_x", "_y", "_z"}) sequence.columns.push_back(joint.name + axis);
  }
  sequence.name = std::filesystem::path(file).stem().string();
  sequence.source = file;
  sequence.frame_rate = header.frame_time > 0 ? snap_frame_rate(1.0 / header.frame_time) : 0.0;
  sequence.values.resize(header.frames, static_cast<long>(3 * joints.size()));

  std::vector<double> channels(num_channels);
  std::vector<Eigen::Matrix3d> world_rotation(joints.size());
  for (long f = 0; f < header.frames; ++f) {
    const std::vector<std::string_view> words = split_words(rows[f]->text);
    if (words.size() != num_channels) {
      throw InputError(located(file, rows[f]->number, "expected " + std::to_string(num_channels) +
                                                          " channel values (as the hierarchy declares), found " +
                                                          std::to_string(words.size())));
    }
    for (size_t c = 0; c < num_channels; ++c) channels[c] = expect_number(words[c], file, rows[f]->number, "a number");
    pose_frame(joints, channels.data(), sequence.values.row(f).data(), world_rotation);
  }
  return sequence;
}

Sequence read_bvh(const std::string& path) { return parse_bvh(read_file_bytes(path), path); }

}  // namespace switchdyn
