#pragma once
// Hiding observed entries for missing-data experiments: gaps of whole markers (the 3 channels
// of a joint or marker; 1 channel when the sequence has no x/y/z triplets) over runs of
// frames, until a given fraction of the observed entries is hidden. The hidden values are the
// ground truth a fill-in is scored against.

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

using HiddenMask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct HideOptions {
  double fraction = 0.1;  // of the observed entries, in [0, 1)
  int min_length = 1;     // gap length in frames, drawn uniformly from [min_length, max_length]
  int max_length = 1;
  uint64_t seed = 0;      // seeds std::mt19937_64: the same seed hides the same entries
};

struct HiddenSequence {
  Sequence sequence;          // the input with the hidden entries set to NaN
  HiddenMask mask;            // T x D, true where an entry was hidden
  long num_hidden = 0;
  long num_observed = 0;      // observed entries of the input
  double hidden_fraction() const { return num_observed ? static_cast<double>(num_hidden) / num_observed : 0.0; }
};

HiddenSequence hide_entries(const Sequence& sequence, const HideOptions& options);

// One hidden entry: its frame (0-based), channel index and true value.
struct HiddenEntry {
  int frame = 0;
  int channel = 0;
  double value = 0.0;
};

// Writes the hidden entries of `original` as CSV "frame,channel,value" (channel by column
// name, frames 0-based), in frame order, atomically.
void write_hidden_entries(const std::string& path, const Sequence& original, const HiddenMask& mask);

// Reads such a file back, mapping channel names to the columns of `sequence`.
std::vector<HiddenEntry> read_hidden_entries(const std::string& path, const Sequence& sequence);

}  // namespace switchdyn
