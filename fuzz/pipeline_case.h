#pragma once
// The whole pipeline under arbitrary numbers: bytes become a small numeric data set and a model
// shape (decode_pipeline_case), and run_pipeline_case runs the CLI's fit, infer (both
// protocols), segment, impute and forecast on it in-process. The property: each command either
// succeeds and every number in its outputs is finite, or it exits 2 (bad input) or 1 (run-time
// failure) and writes nothing. Shared by the libFuzzer target (fuzz/fuzz_pipeline.cc) and the
// seeded property test (tests/core/pipeline_property_test.cc).

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct PipelineCase {
  std::vector<RowMatrix> sequences;  // NaN = missing
  int states = 2;
  int latent = 2;
  std::string lags = "1,2";
  std::string transition = "mlp";
  std::string switching = "recurrent";
  uint64_t seed = 0;
  // What was drawn (see decode_pipeline_case): signal kind 0..7, values x 10^scale_exponent
  // + 10^offset_exponent (no offset when the two are equal), spikes 0..3, missing pattern 0..7.
  int signal = 0;
  int scale_exponent = 0;
  int offset_exponent = 0;
  int spikes = 0;
  int missing_pattern = 0;

  // Ordinary data: sines, random walks or noise of unit scale, no spikes, at most scattered gaps.
  bool ordinary() const;

  std::string describe() const;  // one line: sequences, frames, channels, model shape, what was drawn
};

// Every input decodes to a case: the bytes choose the shape (sequences of 1..3 of length
// max(lag)+1..200, 1..8 channels), the signal (sines, random walks, constant channels, repeated
// frames, one distinct frame, a few distinct frames), its magnitude (1e-300..1e300 and offsets
// that swamp the variation), spikes (up to the largest double, denormals), the missing pattern
// (whole frames, whole channels, alternating, scattered, all but one frame), S (1..64, the
// limit) and K (1..10, and 64, past the limit of every transition); a pseudo-random stream
// seeded from the bytes fills in the values.
PipelineCase decode_pipeline_case(const uint8_t* data, size_t size);

// Bytes, drawn from `seed`, that decode to an ordinary() case with S <= 8, K <= 10 and sequences
// of 40 frames or more.
std::vector<uint8_t> ordinary_case_bytes(uint64_t seed);

// A broken property, with the case and the command that broke it.
class PipelineViolation : public std::logic_error {
 public:
  explicit PipelineViolation(const std::string& message) : std::logic_error(message) {}
};

struct PipelineOutcome {
  std::vector<std::string> commands;  // e.g. "fit", "infer smoothed", ...
  std::vector<int> exit_codes;        // one per command run
};

// Writes the case's CSV files under `dir` (emptied first) and runs the commands there; a command
// after a failed fit is not run. Throws PipelineViolation when the property fails.
PipelineOutcome run_pipeline_case(const PipelineCase& pipeline_case, const std::string& dir);

}  // namespace switchdyn
