#pragma once
// switchdyn's public C++ API: everything a pipeline needs to read motion, fit a switching model,
// infer and segment new data, and save and reload the model. The headers below (and the ones
// they include) are the ones `cmake --install` puts under include/switchdyn/; every other header
// of the source tree is internal and may change without notice. docs/api.md shows an example.

#include "datasets/errors.h"       // InputError: bad input (a file, a field, an option value)
#include "datasets/motion_file.h"  // load_motion_file, read_motion_file, LoadOptions (BVH, AMC, C3D, CSV, NPY, H5)
#include "datasets/sequence.h"     // Sequence: T frames x D channels, NaN where missing
#include "ceres_model/model_config.h"  // ModelConfig: states, latent size, lags, transition type
#include "solvers/train/fit.h"     // fit_model, FitOptions, FitResult; infer_posteriors, InferOptions
#include "solvers/infer/inference.h"  // run_inference: posteriors, predictions and their scores
#include "solvers/infer/segment.h"    // segment_states, segments_from_states, summarize_segments
#include "solvers/model/model.h"      // Model: what a fit learnt
#include "solvers/model/model_io.h"   // save_model, load_model

namespace switchdyn {

// For a host program that fits or infers often, called once at start (as the CLI does): keeps
// memory freed by one Ceres solve for the next instead of returning it to the system, a
// process-wide malloc setting the library itself never makes; whether it took effect (false
// without glibc's allocator). Defined with the runtime internals (solvers/runtime/allocator.h).
bool retain_freed_memory();

}  // namespace switchdyn
