#pragma once
// C3D motion-capture files, 3-D point data only (analog samples are skipped).
//
// Reads the three processor formats (Intel, DEC with its VAX floats, MIPS big-endian), float
// and scaled-integer samples (a negative POINT:SCALE means float), and the parameters
// POINT:LABELS (with LABELS2, LABELS3...), RATE, SCALE, UNITS, USED, DATA_START and FRAMES,
// falling back on the header where a parameter is absent. A sample whose residual is negative,
// or whose x, y and z are all zero (how occlusions are stored), becomes NaN. Every read is
// bounds-checked: a parameter section or data that runs past the end of the file is an
// InputError naming the byte offset. Columns are "<label>_x", "<label>_y", "<label>_z", the
// label without its "Subject:" prefix (unless that would make two equal), commas and spaces
// turned to '_', unnamed markers "m<k>"; values keep the file's POINT:UNITS.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// What the file said about itself, beyond the samples.
struct C3dInfo {
  enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };
  Processor processor = Processor::kIntel;
  bool float_data = true;
  double scale = 1.0;             // POINT:SCALE (its magnitude scales integer samples)
  int first_frame = 1;            // as the header numbers frames
  int analog_per_frame = 0;       // analog samples per 3-D frame, skipped
  std::string units;              // POINT:UNITS, e.g. "mm"
  std::string label_source;       // "POINT:LABELS" or the sidecar's path

  // Metres per unit from POINT:UNITS (mm, cm, m, in); 0 when unknown.
  double metres_per_unit() const;
};

// Parses C3D bytes; `file` names it in errors. When `labels` is not empty it names the markers
// (one per point, in order) instead of POINT:LABELS.
Sequence parse_c3d(const std::string& bytes, const std::string& file, const std::vector<std::string>& labels = {},
                   C3dInfo* info = nullptr);

// Reads a .c3d file, taking marker names from "<stem>.labels.xml" beside it when that exists.
Sequence read_c3d(const std::string& path, C3dInfo* info = nullptr);

// The <Name> elements of a label list (QTM "Label_List" XML), in order.
std::vector<std::string> parse_label_xml(const std::string& text, const std::string& file);

}  // namespace switchdyn
