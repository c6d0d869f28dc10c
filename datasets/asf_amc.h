#pragma once
// Acclaim ASF (skeleton) + AMC (motion): the CMU motion-capture database's native format.
//
// Forward kinematics follows the Acclaim convention: for each bone, C is the rotation given by
// its `axis` angles in the stated order ("XYZ" rotates about x first, so C = Rz·Ry·Rx), M is
// the rotation of the frame's dof values in the order the `dof` line lists them, and the
// bone's world rotation is G = G_parent · C · M · C⁻¹; the bone's end point is
// end = parent end + G · direction · length. The root's C comes from `orientation` in `axis`
// order, its M from the rotation channels of `order`, its position from the translation
// channels (the ASF `position` where `order` has none).
//
// Units: positions are kept in the file's own length unit (the numbers as written in the ASF
// and in the AMC root translation; nothing is multiplied out). The ASF `:units length L` says
// that one such unit is 1/L inches: the CMU files' `length 0.45` makes it 2.22 in = 5.644 cm.
// metres_per_unit() gives the factor to metres, which preprocessing uses to convert units.
// Angles follow the ASF `angle deg|rad` (AMC values too, unless the AMC says :DEGREES or
// :RADIANS).
//
// The joints of a sequence are "root" (the root position) and the end point of every bone,
// named by the bone ("lfemur" is the knee), parents before children.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// The CMU database records at 120 fps; AMC files do not say their rate.
constexpr double kCmuFrameRate = 120.0;

// One degree of freedom of a bone or of the root: a rotation about, or a translation along,
// an axis, or ("l") a change of bone length.
struct AsfDof {
  enum class Kind { kRotation, kTranslation, kLength };
  Kind kind = Kind::kRotation;
  int axis = 0;  // 0 x, 1 y, 2 z (unused for kLength)
};

struct AsfBone {
  std::string name;
  int parent = -1;                                          // index in bones; -1: the root
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();      // unit vector, world frame at rest
  double length = 0.0;                                      // file length units
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();       // C
  std::vector<AsfDof> dofs;                                 // the order AMC values come in
};

struct AsfSkeleton {
  std::string source;
  double mass_unit = 1.0;
  double length_unit = 1.0;  // the ASF `length` unit
  bool degrees = true;       // the ASF `angle` unit
  std::vector<AsfDof> root_order;
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();  // C of the root
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  std::vector<AsfBone> bones;  // parents before children

  // Metres per file length unit (0.0254 / length unit), for unit conversion.
  double metres_per_unit() const { return length_unit > 0 ? 0.0254 / length_unit : 0.0; }
  // Index of the named bone in bones, -1 when absent.
  int bone_index(const std::string& name) const;
};

AsfSkeleton parse_asf(const std::string& text, const std::string& file);
AsfSkeleton read_asf(const std::string& path);

// Parses AMC text against a skeleton: every frame gives the dof values of any subset of the
// bones (bones it leaves out keep their rest pose); a bone the skeleton lacks, or a bone line
// with the wrong number of values, is an InputError naming the line.
Sequence parse_amc(const std::string& text, const std::string& file, const AsfSkeleton& skeleton,
                   double frame_rate = kCmuFrameRate);
Sequence read_amc(const std::string& path, const AsfSkeleton& skeleton, double frame_rate = kCmuFrameRate);

}  // namespace switchdyn
