#pragma once
// BVH (Biovision hierarchy) motion files: any joint tree, any channel order per joint, End
// Sites, tabs/spaces and LF/CRLF/CR line endings. Forward kinematics turns each frame into
// world positions of every joint, End Sites included.
//
// Conventions (the ones BVH exporters use):
//  - a joint's rotation is the product of its rotation channels in the order listed, so
//    "Zrotation Yrotation Xrotation" gives R = Rz·Ry·Rx (angles in degrees);
//  - a joint's translation from its parent is its OFFSET, each component replaced by the
//    matching position channel when the joint has one (the root's Xposition... channels);
//  - world position of joint j = position of its parent + R_world(parent)·translation_j, and
//    R_world(j) = R_world(parent)·R_j.
// Positions stay in the file's length unit (BVH does not say which).

#include <string>

#include "datasets/sequence.h"

namespace switchdyn {

// An End Site is named after its joint with this suffix ("LeftToeBase_end"); preprocessing
// recognises End Sites by it.
inline const char* const kEndSiteSuffix = "_end";

// Parses BVH text; `file` names it in error messages and is the sequence's source. The
// sequence is named by the file stem, holds one x/y/z triplet per joint in hierarchy order
// (parents before children) and frame_rate = 1 / Frame Time (snapped to a whole number when
// within 1e-4 relative, as "Frame Time: .0083333" means 120 fps).
Sequence parse_bvh(const std::string& text, const std::string& file);

// Reads and parses a .bvh file.
Sequence read_bvh(const std::string& path);

}  // namespace switchdyn
