#pragma once
// The frames of several sequences as one feature matrix, as the baseline segmenters see them:
// gaps filled, channels standardised over all sequences, optionally reduced to their leading
// principal components.

#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// All sequences' frames stacked: sequence i owns rows [begin[i], begin[i + 1]).
struct StackedFrames {
  RowMatrix values;         // N x F
  std::vector<long> begin;  // one more entry than there are sequences

  int num_sequences() const { return static_cast<int>(begin.size()) - 1; }
  long length(int i) const { return begin[i + 1] - begin[i]; }
  auto rows_of(int i) const { return values.middleRows(begin[i], length(i)); }
};

// Missing entries filled per channel by linear interpolation (the nearest observed value held
// before the first and after the last), then each channel standardised to mean 0 and sd 1 over
// all sequences. A channel with no observed entry or no spread is dropped (it carries nothing
// and would divide by zero); one missing from a whole sequence but seen elsewhere is set to its
// mean there. The result may have no column when every channel is dropped.
StackedFrames standardized_frames(const std::vector<const RowMatrix*>& sequences);

// Scores of the rows of a centred N x F matrix on its leading min(count, F) principal axes,
// the eigenvectors of the covariance with the largest eigenvalues, largest first.
RowMatrix principal_component_scores(const RowMatrix& centred, int count);

}  // namespace switchdyn
