#include "datasets/bvh_writer.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "datasets/bvh.h"
#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/rotation.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTiny = 1e-9;

int axis_of(char c) { return axis_index(c); }

Eigen::Matrix3d rotation_from_angles(const std::string& order, const Eigen::Vector3d& radians) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) r = r * axis_rotation(axis_of(order[i]), radians[i]);
  return r;
}

double wrap_near(double angle, double reference) {
  return angle + 2 * kPi * std::round((reference - angle) / (2 * kPi));
}

// Angles (radians) of R = R_a R_b R_c in `order`, the one of the two Tait-Bryan solutions
// nearest to `previous` after unwrapping by whole turns (continuous curves for an animator).
Eigen::Vector3d euler_angles_near(const Eigen::Matrix3d& r, const std::string& order, const Eigen::Vector3d& previous) {
  const int a = axis_of(order[0]), b = axis_of(order[1]), c = axis_of(order[2]);
  const Eigen::Vector3d e = r.eulerAngles(a, b, c);
  std::vector<Eigen::Vector3d> candidates{e};
  for (double sign : {1.0, -1.0}) candidates.emplace_back(e[0] + kPi, sign * kPi - e[1], e[2] + kPi);
  Eigen::Vector3d best = e;
  double best_distance = INFINITY;
  for (Eigen::Vector3d q : candidates) {
    if ((rotation_from_angles(order, q) - r).norm() > 1e-6) continue;
    for (int i = 0; i < 3; ++i) q[i] = wrap_near(q[i], previous[i]);
    const double d = (q - previous).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best = q;
    }
  }
  return best;
}

// The smallest rotation taking unit vector u onto unit vector v.
Eigen::Matrix3d swing(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  return Eigen::Quaterniond::FromTwoVectors(u, v).toRotationMatrix();
}

bool valid_order(const std::string& order) {
  return order.size() == 3 && axis_of(order[0]) >= 0 && axis_of(order[1]) >= 0 && axis_of(order[2]) >= 0 &&
         axis_of(order[0]) != axis_of(order[1]) && axis_of(order[1]) != axis_of(order[2]) && axis_of(order[0]) != axis_of(order[2]);
}

std::vector<Eigen::Vector3d> rest_positions(const BvhRig& rig) {
  std::vector<Eigen::Vector3d> rest(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j) {
    const BvhRigJoint& joint = rig.joints[j];
    rest[j] = joint.parent < 0 ? joint.offset : rest[joint.parent] + joint.offset;
  }
  return rest;
}

}  // namespace

int BvhRig::index_of(const std::string& name) const {
  for (size_t j = 0; j < joints.size(); ++j) if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

std::vector<Eigen::Matrix3d> world_rotations(const BvhRig& rig, const std::vector<Eigen::Matrix3d>& local) {
  std::vector<Eigen::Matrix3d> world(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j) {
    const int p = rig.joints[j].parent;
    world[j] = p < 0 ? local[j] : world[p] * local[j];
  }
  return world;
}

BvhRigMotion parse_bvh_rig(const std::string& text, const std::string& file) {
  // read_bvh checks the file thoroughly (and names its lines); the scan below then only walks
  // a well-formed hierarchy, taking the joint names from it so both agree.
  const Sequence checked = parse_bvh(text, file);
  BvhRigMotion out;
  out.frame_rate = checked.frame_rate;
  struct Channel { bool rotation; int axis; };
  std::vector<std::vector<Channel>> channels;
  std::vector<int> open;
  const std::vector<TextLine> lines = split_text_lines(text);
  size_t line = 0;
  bool motion = false;
  for (; line < lines.size() && !motion; ++line) {
    const std::vector<std::string_view> words = split_words(lines[line].text);
    for (size_t w = 0; w < words.size(); ++w) {
      const std::string word = lower_ascii(words[w]);
      if (word == "root" || word == "joint" || word == "end") {
        BvhRigJoint joint;
        joint.parent = open.empty() ? -1 : open.back();
        joint.end_site = word == "end";
        joint.name = checked.joints.at(out.rig.joints.size());
        open.push_back(static_cast<int>(out.rig.joints.size()));
        out.rig.joints.push_back(joint);
        channels.emplace_back();
        w = words.size();  // the name (or "Site") ends the line's meaning
      } else if (word == "offset") {
        double v[3];
        for (int k = 0; k < 3; ++k) parse_number(words.at(w + 1 + k), &v[k]);
        out.rig.joints[open.back()].offset = Eigen::Vector3d(v[0], v[1], v[2]);
        w += 3;
      } else if (word == "channels") {
        double n = 0;
        parse_number(words.at(w + 1), &n);
        std::string order;
        for (int c = 0; c < static_cast<int>(n); ++c) {
          const std::string name = lower_ascii(words.at(w + 2 + c));
          const bool rotation = name.compare(1, 8, "rotation") == 0;
          channels[open.back()].push_back({rotation, axis_index(name[0])});
          if (rotation) order += static_cast<char>(std::toupper(name[0]));
        }
        if (valid_order(order)) out.rig.joints[open.back()].rotation_order = order;
        w += 1 + static_cast<size_t>(n);
      } else if (word == "}") {
        open.pop_back();
      } else if (word == "motion") {
        motion = true;
        break;
      }
    }
  }
  // "Frames:" and "Frame Time:" lines, then one line per frame.
  int header = 0;
  for (; line < lines.size() && header < 2; ++line) {
    if (!trim_view(lines[line].text).empty()) ++header;
  }
  for (; line < lines.size(); ++line) {
    const std::vector<std::string_view> words = split_words(lines[line].text);
    if (words.empty()) continue;
    std::vector<Eigen::Matrix3d> local(out.rig.joints.size(), Eigen::Matrix3d::Identity());
    size_t w = 0;
    for (size_t j = 0; j < channels.size(); ++j) {
      for (const Channel& c : channels[j]) {
        double value = 0;
        parse_number(words[w++], &value);
        if (c.rotation) local[j] = local[j] * axis_rotation(c.axis, value * kDegreesToRadians);
      }
    }
    out.local_rotations.push_back(std::move(local));
  }
  return out;
}

BvhRigMotion read_bvh_rig(const std::string& path) { return parse_bvh_rig(read_file_bytes(path), path); }

BvhRig rig_from_asf(const AsfSkeleton& skeleton) {
  // An Acclaim bone turns about its own start, so sibling bones move independently; a BVH
  // joint moves all its children together. Where a joint has several child bones, each gets a
  // zero-length joint of its own at the start ("<bone>_base") to carry its rotation.
  std::vector<int> child_bones(skeleton.bones.size() + 1, 0);
  for (const AsfBone& bone : skeleton.bones) ++child_bones[bone.parent + 1];
  BvhRig rig;
  BvhRigJoint root;
  root.name = "root";
  rig.joints.push_back(root);
  std::vector<int> joint_of(skeleton.bones.size() + 1, 0);  // skeleton joint (root, bones) -> rig joint
  for (size_t b = 0; b < skeleton.bones.size(); ++b) {
    const AsfBone& bone = skeleton.bones[b];
    int parent = joint_of[bone.parent + 1];
    if (child_bones[bone.parent + 1] > 1) {
      BvhRigJoint base;
      base.name = bone.name + "_base";
      base.parent = parent;
      rig.joints.push_back(base);
      parent = static_cast<int>(rig.joints.size()) - 1;
    }
    BvhRigJoint joint;
    joint.name = bone.name;
    joint.parent = parent;
    joint.offset = bone.direction * bone.length;
    rig.joints.push_back(joint);
    joint_of[b + 1] = static_cast<int>(rig.joints.size()) - 1;
  }
  return rig;
}

std::string BvhExport::BriefReport() const {
  char text[160];
  std::snprintf(text, sizeof text, "%ld frames, %zu joints (%ld matched), position error RMS %.4g, max %.4g",
                static_cast<long>(channels.rows()), rig.joints.size(), matched_joints, rms_error, max_error);
  return text;
}

BvhExport fit_bvh_export(const BvhRig& input_rig, const Sequence& positions, const BvhFitOptions& options) {
  const int n = static_cast<int>(input_rig.joints.size());
  const long frames = positions.num_frames();
  if (n == 0 || input_rig.joints[0].parent != -1) throw InputError("BVH export: the skeleton has no root joint");
  // Target column of each rig joint (its _x column), -1 when the positions do not give it.
  std::vector<long> target(n, -1);
  long matched = 0;
  for (int j = 0; j < n; ++j) {
    const auto it = std::find(positions.columns.begin(), positions.columns.end(), input_rig.joints[j].name + "_x");
    const long c = it - positions.columns.begin();
    if (it != positions.columns.end() && c + 2 < positions.num_channels() &&
        positions.columns[c + 1] == input_rig.joints[j].name + "_y" && positions.columns[c + 2] == input_rig.joints[j].name + "_z") {
      target[j] = c;
      ++matched;
    }
  }
  if (matched == 0) {
    throw InputError((positions.source.empty() ? positions.name : positions.source) +
                     ": no column names a joint of the skeleton as <joint>_x,_y,_z (first joint: " + input_rig.joints[0].name + ")");
  }
  auto p_of = [&](long t, int j) { return Eigen::Vector3d(positions.values.row(t).segment<3>(target[j]).transpose()); };

  // Bone lengths. Each target joint c and its nearest target ancestor a span a chain of rig
  // offsets; the chain is scaled so its rest length is the mean distance |P_c - P_a|.
  BvhExport result;
  result.rig = input_rig;
  result.frame_rate = options.frame_rate;
  result.matched_joints = matched;
  BvhRig& rig = result.rig;
  std::vector<Eigen::Vector3d> rest = rest_positions(input_rig);
  std::vector<double> scale(n, NAN);
  double measured_sum = 0, rest_sum = 0;
  for (int c = 0; c < n; ++c) {
    if (target[c] < 0) continue;
    int a = input_rig.joints[c].parent;
    while (a >= 0 && target[a] < 0) a = input_rig.joints[a].parent;
    if (a < 0) continue;
    const double rest_length = (rest[c] - rest[a]).norm();
    double sum = 0;
    long count = 0;
    for (long t = 0; t < frames; ++t) {
      const double d = (p_of(t, c) - p_of(t, a)).norm();
      if (std::isfinite(d)) {
        sum += d;
        ++count;
      }
    }
    if (rest_length < kTiny || count == 0) continue;
    measured_sum += sum / count;
    rest_sum += rest_length;
    for (int k = c; k != a; k = input_rig.joints[k].parent) {
      if (std::isnan(scale[k])) scale[k] = sum / count / rest_length;
    }
  }
  const double global = rest_sum > kTiny ? measured_sum / rest_sum : 1.0;
  for (int j = 0; j < n; ++j) {
    rig.joints[j].offset *= options.bone_lengths_from_positions && std::isfinite(scale[j]) ? scale[j] : global;
  }
  rest = rest_positions(rig);

  // Targets of each joint: the first target joint down each branch below it, with its rest
  // vector (the joints in between held at their rest pose).
  struct Aim { int joint; Eigen::Vector3d rest; };
  std::vector<std::vector<Aim>> aims(n);
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) children[rig.joints[j].parent].push_back(j);
  for (int j = 0; j < n; ++j) {
    std::function<void(int)> descend = [&](int k) {
      if (target[k] >= 0) {
        if ((rest[k] - rest[j]).norm() > kTiny) aims[j].push_back({k, rest[k] - rest[j]});
        return;
      }
      for (int c : children[k]) descend(c);
    };
    for (int c : children[j]) descend(c);
  }

  int num_channels = 0;
  std::vector<int> first_channel(n, -1);
  for (int j = 0; j < n; ++j) {
    if (rig.joints[j].end_site) continue;
    if (!valid_order(rig.joints[j].rotation_order)) rig.joints[j].rotation_order = "ZXY";
    first_channel[j] = num_channels;
    num_channels += j == 0 ? 6 : 3;
  }
  result.channels = RowMatrix::Zero(frames, num_channels);
  std::vector<Eigen::Matrix3d> previous_local(n, Eigen::Matrix3d::Identity());
  std::vector<Eigen::Vector3d> previous_angles(n, Eigen::Vector3d::Zero());
  double error_sum = 0;
  long error_count = 0;
  for (long t = 0; t < frames; ++t) {
    const std::vector<Eigen::Matrix3d>* reference = nullptr;
    if (!options.twist_world_rotations.empty()) {
      const long row = std::lround(options.twist_first + t * options.twist_step);
      if (row >= 0 && row < static_cast<long>(options.twist_world_rotations.size())) reference = &options.twist_world_rotations[row];
    }
    std::vector<Eigen::Vector3d> x(n);
    std::vector<Eigen::Matrix3d> world(n);
    for (int j = 0; j < n; ++j) {
      const int p = rig.joints[j].parent;
      if (p < 0) {
        x[j] = target[j] >= 0 && p_of(t, j).allFinite() ? p_of(t, j) : rig.joints[j].offset;
      } else {
        x[j] = x[p] + world[p] * rig.joints[j].offset;
      }
      const Eigen::Matrix3d parent_world = p < 0 ? Eigen::Matrix3d::Identity() : world[p];
      if (rig.joints[j].end_site) {
        world[j] = parent_world;
        continue;
      }
      // The reference keeps what positions cannot fix: the input's rotation, else the last frame's.
      const Eigen::Matrix3d ref = reference && static_cast<int>(reference->size()) == n ? (*reference)[j] : parent_world * previous_local[j];
      std::vector<Eigen::Vector3d> from, to;
      for (const Aim& aim : aims[j]) {
        const Eigen::Vector3d v = p_of(t, aim.joint) - x[j];
        if (!v.allFinite() || v.norm() < kTiny) continue;
        from.push_back(aim.rest.normalized());
        to.push_back(v.normalized());
      }
      Eigen::Matrix3d g = ref;
      bool solved = false;
      if (from.size() >= 2) {
        // Wahba: maximise sum to_k . (G from_k) over rotations G.
        Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
        for (size_t k = 0; k < from.size(); ++k) b += to[k] * from[k].transpose();
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
        if (svd.singularValues()[1] > 1e-6 * svd.singularValues()[0]) {
          Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
          d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
          g = svd.matrixU() * d * svd.matrixV().transpose();
          solved = true;
        }
      }
      if (!solved && !from.empty()) {
        Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
        for (size_t k = 0; k < from.size(); ++k) {
          mean_from += from[k];
          mean_to += to[k];
        }
        if (mean_from.norm() > kTiny && mean_to.norm() > kTiny) g = swing(ref * mean_from.normalized(), mean_to.normalized()) * ref;
      }
      world[j] = g;
      const Eigen::Matrix3d local = parent_world.transpose() * g;
      previous_local[j] = local;
      const Eigen::Vector3d angles = euler_angles_near(local, rig.joints[j].rotation_order, previous_angles[j]);
      previous_angles[j] = angles;
      int c = first_channel[j];
      if (p < 0) {
        result.channels.row(t).segment<3>(c) = x[j].transpose();
        c += 3;
      }
      result.channels.row(t).segment<3>(c) = (angles / kDegreesToRadians).transpose();
    }
    for (int j = 0; j < n; ++j) {
      if (target[j] < 0) continue;
      const Eigen::Vector3d e = x[j] - p_of(t, j);
      if (!e.allFinite()) continue;
      error_sum += e.squaredNorm();
      ++error_count;
      result.max_error = std::max(result.max_error, e.norm());
    }
  }
  // The root's offset is carried by its position channels.
  rig.joints[0].offset.setZero();
  result.rms_error = error_count ? std::sqrt(error_sum / error_count) : 0.0;
  return result;
}

std::string format_bvh(const BvhExport& m) {
  const BvhRig& rig = m.rig;
  const int n = static_cast<int>(rig.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) children[rig.joints[j].parent].push_back(j);
  std::string out = "HIERARCHY\n";
  char buffer[160];
  auto offset_line = [&](const std::string& indent, const Eigen::Vector3d& o) {
    std::snprintf(buffer, sizeof buffer, "%sOFFSET %.6f %.6f %.6f\n", indent.c_str(), o.x(), o.y(), o.z());
    out += buffer;
  };
  std::function<void(int, int)> write_joint = [&](int j, int depth) {
    const std::string indent(2 * depth, ' '), inner(2 * depth + 2, ' ');
    const BvhRigJoint& joint = rig.joints[j];
    if (joint.end_site) {
      out += indent + "End Site\n" + indent + "{\n";
      offset_line(inner, joint.offset);
      out += indent + "}\n";
      return;
    }
    out += indent + (j == 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + indent + "{\n";
    offset_line(inner, joint.offset);
    out += inner + (j == 0 ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3");
    for (char axis : joint.rotation_order) out += std::string(" ") + static_cast<char>(std::toupper(axis)) + "rotation";
    out += "\n";
    for (int c : children[j]) write_joint(c, depth + 1);
    // BVH has no childless JOINT: a leaf that is a joint of the data ends in a zero End Site.
    if (children[j].empty()) out += inner + "End Site\n" + inner + "{\n" + inner + "  OFFSET 0.000000 0.000000 0.000000\n" + inner + "}\n";
    out += indent + "}\n";
  };
  write_joint(0, 0);
  std::snprintf(buffer, sizeof buffer, "MOTION\nFrames: %ld\nFrame Time: %.7f\n", static_cast<long>(m.channels.rows()),
                m.frame_rate > 0 ? 1.0 / m.frame_rate : 1.0 / 30.0);
  out += buffer;
  // Channels are stored in rig order; the file lists them in hierarchy (depth-first) order,
  // which differs when the rig's parents-before-children order is not depth-first (ASF).
  std::vector<int> first_channel(n, -1), depth_first;
  for (int j = 0, c = 0; j < n; ++j) {
    if (rig.joints[j].end_site) continue;
    first_channel[j] = c;
    c += j == 0 ? 6 : 3;
  }
  std::function<void(int)> visit = [&](int j) {
    if (!rig.joints[j].end_site) depth_first.push_back(j);
    for (int c : children[j]) visit(c);
  };
  visit(0);
  for (long t = 0; t < m.channels.rows(); ++t) {
    bool first = true;
    for (int j : depth_first) {
      for (int k = 0; k < (j == 0 ? 6 : 3); ++k) {
        std::snprintf(buffer, sizeof buffer, first ? "%.6f" : " %.6f", m.channels(t, first_channel[j] + k));
        out += buffer;
        first = false;
      }
    }
    out += "\n";
  }
  return out;
}

void write_bvh(const std::string& path, const BvhExport& motion) { write_file_atomically(path, format_bvh(motion)); }

}  // namespace switchdyn
