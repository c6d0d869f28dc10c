#pragma once
// The checkpoint file of a fit (fit --checkpoint / --resume): a versioned text file holding the
// model (its own format, see model_io.h), every posterior, the round history, the random-number
// state and the trust-region radii, with a checksum over all of it. Written atomically.

#include <string>

#include "solvers/train/fit.h"

namespace switchdyn {

void save_checkpoint(const FitCheckpoint& checkpoint, const std::string& path);

// InputError naming the file and line when it is missing, truncated, corrupted or of a newer format.
FitCheckpoint load_checkpoint(const std::string& path);

}  // namespace switchdyn
