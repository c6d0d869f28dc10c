#pragma once
// The self-contained HTML skeleton viewer: one file with its script, style and data inline,
// that opens from the file system with no server and no network. It plays the motions side
// by side (bones between parent and child joints, or points for marker data), with play/pause,
// a time slider, the frame rate, an orbiting camera and the colour of the current frame's state.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct ViewerMotion {
  std::string label;        // shown above its panel: "observed", "predicted", "generated 35_01"
  std::string kind;         // "observed", "predicted" or "generated": chooses the bone colour
  RowMatrix positions;      // T x 3J, joint j at columns 3j..3j+2; NaN where missing
  std::vector<int> states;  // per frame; empty when unknown
};

struct ViewerScene {
  std::string title;
  std::vector<std::string> joints;  // one per point
  std::vector<int> parents;         // per joint, -1 for a root; empty: points only (markers)
  int up_axis = 1;                  // 0 x, 1 y, 2 z
  bool planar = false;              // 2-D data (z = 0): a side view with a trail
  double frame_rate = 30.0;         // playback rate the page starts with
  int num_states = 0;
  std::vector<ViewerMotion> motions;
};

// The page's HTML.
std::string viewer_html(const ViewerScene& scene);

// Points of a sequence for the viewer: x/y/z triplets as they are (the scene gets the joint
// names and, for skeletons, the parents), or, for 2-D data, channel pairs with z = 0.
// InputError when the channels are neither.
ViewerScene scene_skeleton_from(const Sequence& sequence);
RowMatrix viewer_points(const Sequence& reference, const std::vector<std::string>& columns, const RowMatrix& values,
                        const std::string& what);

}  // namespace switchdyn
