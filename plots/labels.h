#pragma once
// Human labels of a sequence, to draw beneath its segmentation strip. A label file is a CSV
// with a header row, in one of three layouts (columns found by name):
//   frame,label                one row per labelled frame;
//   start,end,label            segments in frames, start inclusive, end exclusive;
//   start_s,end_s,label        segments in seconds (needs the frame rate of the states).
// Cells may be quoted with "..."; frames outside [0, num_frames) are ignored.

#include <string>
#include <vector>

namespace switchdyn {

// Per-frame labels ("" where none); InputError naming the file and line on bad input.
std::vector<std::string> read_frame_labels(const std::string& path, int num_frames, double frame_rate);

}  // namespace switchdyn
