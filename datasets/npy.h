#pragma once
// NumPy .npy arrays: 2-D (or 1-D, read as one column) float32/float64, little or big endian,
// C or Fortran order. Columns are named c0..c{D-1}; NaN stays a missing value.

#include <string>

#include "datasets/sequence.h"

namespace switchdyn {

// Parses .npy bytes; `file` names it in errors (which give the byte offset).
Sequence parse_npy(const std::string& bytes, const std::string& file);

Sequence read_npy(const std::string& path);

}  // namespace switchdyn
