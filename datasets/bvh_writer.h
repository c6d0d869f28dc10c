#pragma once
// BVH export of joint positions (predicted or generated motion) on the input's skeleton, so a
// user can retarget it onto a rigged character (e.g. in Blender).
//
// Positions do not fix rotations, so the export fits them: frame by frame, parents before
// children, each joint's world rotation turns its rest-pose bone directions onto the directions
// to its children's target positions — Wahba's problem (solved by SVD) where a joint has two or
// more non-collinear child bones (the hips, the chest), the smallest rotation that aligns the
// one bone direction otherwise. The twist about a single bone, which positions cannot tell,
// comes from the input's own rotation at that frame when it is known (a BVH input), else it is
// carried over from the joint's previous frame (no spurious spinning). Euler angles are written
// in each joint's channel order, unwrapped to stay continuous from frame to frame.
//
// The written file follows datasets/bvh.h's conventions, so read_bvh of it gives back the
// positions up to bone-length variation in the targets (a model's prediction need not keep bone
// lengths; the export uses each bone's mean length over the frames).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "datasets/asf_amc.h"
#include "datasets/sequence.h"

namespace switchdyn {

struct BvhRigJoint {
  std::string name;
  int parent = -1;                                     // index; -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();    // from the parent, rest pose (root: 0)
  bool end_site = false;                               // an End Site: no channels
  std::string rotation_order = "ZXY";                  // axes of the three rotation channels, in file order
};

// A joint tree, parents before children, one root.
struct BvhRig {
  std::vector<BvhRigJoint> joints;
  int index_of(const std::string& name) const;  // -1 when absent
};

// Local rotation matrices of every joint at every frame of a BVH file (identity for End Sites).
using RigRotations = std::vector<std::vector<Eigen::Matrix3d>>;

struct BvhRigMotion {
  BvhRig rig;
  RigRotations local_rotations;  // frames x joints
  double frame_rate = 0.0;
};

// The hierarchy (offsets, channel orders; joint names as read_bvh gives them, End Sites
// included) and the rotations of every frame of a BVH file. InputError as read_bvh.
BvhRigMotion read_bvh_rig(const std::string& path);
BvhRigMotion parse_bvh_rig(const std::string& text, const std::string& file);

// The rig of an ASF skeleton, joints named as read_amc names them: "root" and the end point of
// each bone (a bone's joint sits where it ends), rest offsets = direction x length; a joint
// with several child bones gets a zero-length "<bone>_base" joint per child, since Acclaim
// bones turn independently of their siblings.
BvhRig rig_from_asf(const AsfSkeleton& skeleton);

// World rotations from local ones (G_j = G_parent L_j).
std::vector<Eigen::Matrix3d> world_rotations(const BvhRig& rig, const std::vector<Eigen::Matrix3d>& local);

struct BvhFitOptions {
  double frame_rate = 30.0;
  // Bone lengths: each bone's mean length in the targets (true), or the rig's offsets scaled by
  // one factor fitted to the targets (false; keeps the rig's proportions).
  bool bone_lengths_from_positions = true;
  // World rotations of the input skeleton to take each single-bone joint's twist from: frame t
  // of the positions uses row twist_first + t * twist_step (rounded) while there is one.
  RigRotations twist_world_rotations;
  double twist_first = 0.0, twist_step = 1.0;
};

struct BvhExport {
  BvhRig rig;             // offsets in the positions' units
  RowMatrix channels;     // frames x channels, in the order format_bvh writes them
  double frame_rate = 30.0;
  long matched_joints = 0;     // joints of the rig that the positions give
  double rms_error = 0.0;      // of forward kinematics against the given positions
  double max_error = 0.0;
  std::string BriefReport() const;
};

// Fits rotations on `rig` to the positions, whose columns name joints of the rig as
// <joint>_x,_y,_z (other joints follow their parents). InputError when no joint matches.
BvhExport fit_bvh_export(const BvhRig& rig, const Sequence& positions, const BvhFitOptions& options);

std::string format_bvh(const BvhExport& motion);
void write_bvh(const std::string& path, const BvhExport& motion);  // atomic

}  // namespace switchdyn
