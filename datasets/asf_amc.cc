#include "datasets/asf_amc.h"

#include <filesystem>
#include <map>
#include <set>

#include "datasets/errors.h"
#include "datasets/rotation.h"
#include "datasets/text_scan.h"

namespace switchdyn {

int AsfSkeleton::bone_index(const std::string& name) const {
  for (size_t b = 0; b < bones.size(); ++b) {
    if (bones[b].name == name) return static_cast<int>(b);
  }
  return -1;
}

namespace {

using Words = std::vector<std::string_view>;

[[noreturn]] void fail(const std::string& file, long line, const std::string& message) {
  throw InputError(located(file, line, message));
}

// Rotation of `angles` (radians) applied about the axes of `order` one after the other, the
// first listed first: order "XYZ" gives Rz·Ry·Rx.
Eigen::Matrix3d ordered_rotation(const Eigen::Vector3d& angles, const std::string& order) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int axis = axis_index(c);
    r = axis_rotation(axis, angles[axis]) * r;
  }
  return r;
}

std::string parse_axis_order(std::string_view word, const std::string& file, long line) {
  const std::string order = lower_ascii(word);
  const bool valid = order.size() == 3 && order.find('x') != std::string::npos &&
                     order.find('y') != std::string::npos && order.find('z') != std::string::npos;
  if (!valid) fail(file, line, "expected an axis order such as XYZ, found '" + std::string(word) + "'");
  return order;
}

Eigen::Vector3d parse_vector(const Words& words, size_t first, const std::string& file, long line,
                             const std::string& what) {
  if (words.size() < first + 3) {
    fail(file, line, "expected 3 numbers for " + what + ", found " + std::to_string(words.size() - first));
  }
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = expect_number(words[first + k], file, line, "a number for " + what);
  return v;
}

AsfDof parse_dof(std::string_view word, const std::string& file, long line) {
  const std::string name = lower_ascii(word);
  if (name == "l") return {AsfDof::Kind::kLength, 0};
  const int axis = name.size() == 2 ? axis_index(name[1]) : -1;
  if (axis >= 0 && name[0] == 'r') return {AsfDof::Kind::kRotation, axis};
  if (axis >= 0 && name[0] == 't') return {AsfDof::Kind::kTranslation, axis};
  fail(file, line, "expected a dof (rx ry rz tx ty tz l), found '" + std::string(word) + "'");
}

std::vector<AsfDof> parse_dofs(const Words& words, const std::string& file, long line) {
  std::vector<AsfDof> dofs;
  for (size_t k = 1; k < words.size(); ++k) dofs.push_back(parse_dof(words[k], file, line));
  return dofs;
}

double angle_scale(bool degrees) { return degrees ? kDegreesToRadians : 1.0; }

// A bone as written in :bonedata, before the hierarchy orders the bones.
struct BoneRecord {
  AsfBone bone;
  Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero();
  std::string axis_order = "xyz";
  long line = 0;
};

class AsfParser {
 public:
  AsfParser(const std::string& text, const std::string& file) : lines_(split_text_lines(text)), file_(file) {}

  AsfSkeleton parse() {
    skeleton_.source = file_;
    while (i_ < lines_.size()) {
      const Words words = split_words(lines_[i_].text);
      if (words.empty() || words[0][0] == '#') {
        ++i_;
        continue;
      }
      if (words[0][0] != ':') fail(file_, number(), "expected a section keyword such as :bonedata, found '" + std::string(words[0]) + "'");
      ++i_;
      parse_section(lower_ascii(words[0]));
    }
    if (!saw_hierarchy_) fail(file_, 0, "expected a :hierarchy section, found none");
    finish_bones();
    return skeleton_;
  }

 private:
  long number() const { return i_ < lines_.size() ? lines_[i_].number : (lines_.empty() ? 0 : lines_.back().number); }

  // Words of the next line of the current section; false at the next ':' keyword or the end.
  bool next_section_line(Words* words) {
    while (i_ < lines_.size()) {
      *words = split_words(lines_[i_].text);
      if (words->empty() || (*words)[0][0] == '#') {
        ++i_;
        continue;
      }
      if ((*words)[0][0] == ':') return false;
      ++i_;
      return true;
    }
    return false;
  }
  long last_line() const { return lines_[i_ - 1].number; }

  void parse_section(const std::string& keyword) {
    Words words;
    if (keyword == ":units") {
      while (next_section_line(&words)) parse_unit(words);
    } else if (keyword == ":root") {
      while (next_section_line(&words)) parse_root_line(words);
    } else if (keyword == ":bonedata") {
      while (next_section_line(&words)) parse_bone_block(words);
    } else if (keyword == ":hierarchy") {
      saw_hierarchy_ = true;
      while (next_section_line(&words)) parse_hierarchy_line(words);
    } else {
      while (next_section_line(&words)) {
      }  // :version, :name, :documentation and unknown sections carry nothing FK needs
    }
  }

  void parse_unit(const Words& words) {
    const std::string key = lower_ascii(words[0]);
    if (words.size() < 2) fail(file_, last_line(), "expected a value after '" + key + "'");
    if (key == "angle") {
      const std::string value = lower_ascii(words[1]);
      if (value != "deg" && value != "rad") fail(file_, last_line(), "expected angle deg or rad, found '" + value + "'");
      skeleton_.degrees = value == "deg";
      return;
    }
    const double value = expect_number(words[1], file_, last_line(), "a number for " + key);
    if (value <= 0) fail(file_, last_line(), "expected a positive " + key + " unit");
    if (key == "mass") skeleton_.mass_unit = value;
    if (key == "length") skeleton_.length_unit = value;
  }

  void parse_root_line(const Words& words) {
    const std::string key = lower_ascii(words[0]);
    const long line = last_line();
    if (key == "order") {
      skeleton_.root_order = parse_dofs(words, file_, line);
      for (const AsfDof& dof : skeleton_.root_order) {
        if (dof.kind == AsfDof::Kind::kLength) fail(file_, line, "the root cannot have a length dof");
      }
    } else if (key == "axis") {
      if (words.size() < 2) fail(file_, line, "expected an axis order after 'axis'");
      root_axis_order_ = parse_axis_order(words[1], file_, line);
    } else if (key == "position") {
      skeleton_.root_position = parse_vector(words, 1, file_, line, "the root position");
    } else if (key == "orientation") {
      root_orientation_ = parse_vector(words, 1, file_, line, "the root orientation");
    } else {
      fail(file_, line, "expected order, axis, position or orientation in :root, found '" + std::string(words[0]) + "'");
    }
  }

  void parse_bone_block(const Words& first) {
    if (lower_ascii(first[0]) != "begin") fail(file_, last_line(), "expected 'begin' of a bone, found '" + std::string(first[0]) + "'");
    BoneRecord record;
    record.line = last_line();
    Words words;
    bool has_direction = false;
    while (true) {
      if (!next_section_line(&words)) fail(file_, number(), "expected 'end' of the bone begun on line " + std::to_string(record.line));
      const std::string key = lower_ascii(words[0]);
      if (key == "end") break;
      parse_bone_field(key, words, &record, &has_direction);
    }
    if (record.bone.name.empty()) fail(file_, record.line, "bone has no name");
    if (!has_direction) fail(file_, record.line, "bone '" + record.bone.name + "' has no direction");
    if (!names_.insert(record.bone.name).second || record.bone.name == "root") {
      fail(file_, record.line, "bone name '" + record.bone.name + "' appears twice (or is 'root')");
    }
    records_.push_back(record);
  }

  void parse_bone_field(const std::string& key, const Words& words, BoneRecord* record, bool* has_direction) {
    const long line = last_line();
    AsfBone& bone = record->bone;
    if (key == "name") {
      if (words.size() < 2) fail(file_, line, "expected a bone name after 'name'");
      bone.name = std::string(words[1]);
    } else if (key == "direction") {
      bone.direction = parse_vector(words, 1, file_, line, "the bone direction");
      // The format says unit vector; normalising keeps bone lengths exact with rounded files.
      if (bone.direction.norm() > 0) bone.direction.normalize();
      *has_direction = true;
    } else if (key == "length") {
      if (words.size() < 2) fail(file_, line, "expected a number after 'length'");
      bone.length = expect_number(words[1], file_, line, "a bone length");
      if (bone.length < 0) fail(file_, line, "expected a bone length >= 0");
    } else if (key == "axis") {
      record->axis_angles = parse_vector(words, 1, file_, line, "the bone axis");
      if (words.size() >= 5) record->axis_order = parse_axis_order(words[4], file_, line);
    } else if (key == "dof") {
      bone.dofs = parse_dofs(words, file_, line);
    }
    // id, limits (and their continuation lines), bodymass, cofmass: not needed for positions.
  }

  void parse_hierarchy_line(const Words& words) {
    const std::string key = lower_ascii(words[0]);
    if (key == "begin" || key == "end") return;
    const std::string parent(words[0]);
    if (parent != "root" && !names_.count(parent)) fail(file_, last_line(), "hierarchy names '" + parent + "', which is not a bone of :bonedata");
    for (size_t k = 1; k < words.size(); ++k) {
      const std::string child(words[k]);
      if (!names_.count(child)) fail(file_, last_line(), "hierarchy names '" + child + "', which is not a bone of :bonedata");
      if (!parent_of_.emplace(child, parent).second) fail(file_, last_line(), "bone '" + child + "' is given a second parent");
      children_[parent].push_back(child);
    }
  }

  // Orders the bones parents-first by walking the hierarchy from the root.
  void finish_bones() {
    const double to_radians = angle_scale(skeleton_.degrees);
    skeleton_.root_axis = ordered_rotation(root_orientation_ * to_radians, root_axis_order_);
    std::map<std::string, const BoneRecord*> by_name;
    for (const BoneRecord& record : records_) by_name[record.bone.name] = &record;
    std::vector<std::pair<std::string, int>> pending{{"root", -1}};
    while (!pending.empty()) {
      const auto [name, index] = pending.back();
      pending.pop_back();
      const auto found = children_.find(name);
      if (found == children_.end()) continue;
      for (auto child = found->second.rbegin(); child != found->second.rend(); ++child) {
        const BoneRecord& record = *by_name.at(*child);
        AsfBone bone = record.bone;
        bone.parent = index;
        bone.axis = ordered_rotation(record.axis_angles * to_radians, record.axis_order);
        skeleton_.bones.push_back(bone);
        pending.push_back({*child, static_cast<int>(skeleton_.bones.size()) - 1});
      }
    }
    if (skeleton_.bones.size() != records_.size()) {
      for (const BoneRecord& record : records_) {
        if (skeleton_.bone_index(record.bone.name) < 0) {
          fail(file_, record.line, "bone '" + record.bone.name + "' is not connected to the root in :hierarchy");
        }
      }
    }
  }

  std::vector<TextLine> lines_;
  const std::string& file_;
  size_t i_ = 0;
  AsfSkeleton skeleton_;
  std::string root_axis_order_ = "xyz";
  Eigen::Vector3d root_orientation_ = Eigen::Vector3d::Zero();
  bool saw_hierarchy_ = false;
  std::vector<BoneRecord> records_;
  std::set<std::string> names_;
  std::map<std::string, std::string> parent_of_;
  std::map<std::string, std::vector<std::string>> children_;
};

// The values of one frame: for the root and each bone, the numbers its AMC line gave (empty
// when the frame leaves it out).
struct AmcFrame {
  std::vector<double> root;
  std::vector<std::vector<double>> bones;
};

// Rotation M of a dof list applied in the listed order, plus the translation and length
// change the dofs give.
struct DofMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double length_change = 0.0;
};

DofMotion dof_motion(const std::vector<AsfDof>& dofs, const std::vector<double>& values, double to_radians) {
  DofMotion motion;
  for (size_t k = 0; k < values.size(); ++k) {
    const AsfDof& dof = dofs[k];
    if (dof.kind == AsfDof::Kind::kRotation) {
      motion.rotation = axis_rotation(dof.axis, values[k] * to_radians) * motion.rotation;
    } else if (dof.kind == AsfDof::Kind::kTranslation) {
      motion.translation[dof.axis] = values[k];
    } else {
      motion.length_change = values[k];
    }
  }
  return motion;
}

// Forward kinematics of one frame into positions (root first, then the bones' end points).
void pose_frame(const AsfSkeleton& skeleton, const AmcFrame& frame, double to_radians, double* positions,
                std::vector<Eigen::Matrix3d>& world) {
  const DofMotion root = dof_motion(skeleton.root_order, frame.root, to_radians);
  Eigen::Vector3d root_position = skeleton.root_position;
  for (size_t k = 0; k < frame.root.size(); ++k) {
    if (skeleton.root_order[k].kind == AsfDof::Kind::kTranslation) root_position[skeleton.root_order[k].axis] = frame.root[k];
  }
  const Eigen::Matrix3d& c_root = skeleton.root_axis;
  const Eigen::Matrix3d root_world = c_root * root.rotation * c_root.transpose();
  Eigen::Map<Eigen::Vector3d> root_out(positions);
  root_out = root_position;
  for (size_t b = 0; b < skeleton.bones.size(); ++b) {
    const AsfBone& bone = skeleton.bones[b];
    const DofMotion motion = dof_motion(bone.dofs, frame.bones[b], to_radians);
    const Eigen::Matrix3d& parent_world = bone.parent < 0 ? root_world : world[bone.parent];
    const double* parent_end = positions + 3 * (bone.parent + 1);
    world[b] = parent_world * bone.axis * motion.rotation * bone.axis.transpose();
    // The bone's own dof translation moves its end along its local (C) axes.
    const Eigen::Vector3d reach = bone.direction * (bone.length + motion.length_change) + bone.axis * motion.translation;
    Eigen::Map<Eigen::Vector3d>(positions + 3 * (b + 1)) = Eigen::Map<const Eigen::Vector3d>(parent_end) + world[b] * reach;
  }
}

bool is_frame_number(const Words& words) {
  if (words.size() != 1) return false;
  for (char c : words[0]) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

class AmcParser {
 public:
  AmcParser(const std::string& text, const std::string& file, const AsfSkeleton& skeleton)
      : lines_(split_text_lines(text)), file_(file), skeleton_(skeleton) {
    for (size_t b = 0; b < skeleton.bones.size(); ++b) index_[skeleton.bones[b].name] = static_cast<int>(b);
    to_radians_ = angle_scale(skeleton.degrees);
  }

  Sequence parse(double frame_rate) {
    Sequence sequence = empty_sequence(frame_rate);
    const size_t width = 3 * (skeleton_.bones.size() + 1);
    std::vector<double> positions;
    std::vector<Eigen::Matrix3d> world(skeleton_.bones.size());
    AmcFrame frame;
    bool in_frame = false;
    long frames = 0;
    for (const TextLine& line : lines_) {
      const Words words = split_words(line.text);
      if (words.empty() || words[0][0] == '#') continue;
      if (words[0][0] == ':') {
        parse_header_line(words, line.number, in_frame || frames > 0);
      } else if (is_frame_number(words)) {
        if (in_frame) emit(frame, width, positions, world);
        start_frame(&frame);
        in_frame = true;
        ++frames;
      } else {
        if (!in_frame) fail(file_, line.number, "expected a frame number before the first bone line, found '" + std::string(words[0]) + "'");
        parse_bone_line(words, line.number, &frame);
      }
    }
    if (in_frame) emit(frame, width, positions, world);
    if (frames == 0) fail(file_, lines_.empty() ? 0 : lines_.back().number, "expected frames (a frame number, then bone lines), found none");
    sequence.values = Eigen::Map<RowMatrix>(positions.data(), frames, static_cast<long>(width));
    return sequence;
  }

 private:
  Sequence empty_sequence(double frame_rate) const {
    Sequence sequence;
    sequence.name = std::filesystem::path(file_).stem().string();
    sequence.source = file_;
    sequence.frame_rate = frame_rate;
    sequence.joints.push_back("root");
    sequence.joint_parent.push_back(-1);
    for (const AsfBone& bone : skeleton_.bones) {
      sequence.joints.push_back(bone.name);
      sequence.joint_parent.push_back(bone.parent + 1);
    }
    for (const std::string& joint : sequence.joints) {
      for (const char* axis : {"_x", "_y", "_z"}) sequence.columns.push_back(joint + axis);
    }
    return sequence;
  }

  void parse_header_line(const Words& words, long line, bool after_frames) {
    if (after_frames) fail(file_, line, "expected a bone line or a frame number, found the header keyword '" + std::string(words[0]) + "'");
    const std::string key = lower_ascii(words[0]);
    if (key == ":degrees") to_radians_ = kDegreesToRadians;
    if (key == ":radians") to_radians_ = 1.0;
    // :FULLY-SPECIFIED (every frame lists its bones) needs nothing: any subset is accepted.
  }

  void start_frame(AmcFrame* frame) const {
    frame->root.clear();
    frame->bones.assign(skeleton_.bones.size(), {});
  }

  void parse_bone_line(const Words& words, long line, AmcFrame* frame) {
    const std::string name(words[0]);
    const bool is_root = name == "root";
    const auto found = index_.find(name);
    if (!is_root && found == index_.end()) {
      fail(file_, line, "bone '" + name + "' is not in the skeleton " + skeleton_.source);
    }
    const std::vector<AsfDof>& dofs = is_root ? skeleton_.root_order : skeleton_.bones[found->second].dofs;
    std::vector<double>& values = is_root ? frame->root : frame->bones[found->second];
    if (words.size() - 1 != dofs.size()) {
      fail(file_, line, "bone '" + name + "': expected " + std::to_string(dofs.size()) + " values (its dofs in the skeleton), found " +
                            std::to_string(words.size() - 1));
    }
    values.resize(dofs.size());
    for (size_t k = 0; k < dofs.size(); ++k) values[k] = expect_number(words[k + 1], file_, line, "a number for bone '" + name + "'");
  }

  void emit(const AmcFrame& frame, size_t width, std::vector<double>& positions, std::vector<Eigen::Matrix3d>& world) const {
    positions.resize(positions.size() + width);
    pose_frame(skeleton_, frame, to_radians_, positions.data() + positions.size() - width, world);
  }

  std::vector<TextLine> lines_;
  const std::string& file_;
  const AsfSkeleton& skeleton_;
  std::map<std::string, int> index_;
  double to_radians_ = kDegreesToRadians;
};

}  // namespace

AsfSkeleton parse_asf(const std::string& text, const std::string& file) { return AsfParser(text, file).parse(); }

AsfSkeleton read_asf(const std::string& path) { return parse_asf(read_file_bytes(path), path); }

Sequence parse_amc(const std::string& text, const std::string& file, const AsfSkeleton& skeleton, double frame_rate) {
  return AmcParser(text, file, skeleton).parse(frame_rate);
}

Sequence read_amc(const std::string& path, const AsfSkeleton& skeleton, double frame_rate) {
  return parse_amc(read_file_bytes(path), path, skeleton, frame_rate);
}

}  // namespace switchdyn
