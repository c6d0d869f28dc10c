#pragma once
// Training/held-out splits for choosing a model. Held out means whole sequences when there are
// enough of them, or else a part of each sequence: the last part (holdout), or each of N
// contiguous blocks in turn (folds; the frames before and after a held-out block become two
// training sequences).

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct DataSplit {
  std::string name;  // "holdout", "fold 2/5"
  std::vector<Sequence> train, test;
};

// Holds out the last `fraction` (0 < fraction < 1) of the sequences (at least one, leaving at
// least one), or of the frames of the one sequence there is. Pieces must keep min_frames.
DataSplit holdout_split(const std::vector<Sequence>& sequences, double fraction, int min_frames);

// N-fold cross-validation: sequences dealt into N folds when there are at least N of them, else
// every sequence cut into N contiguous blocks and block i held out in fold i. InputError when a
// piece would have fewer than min_frames frames.
std::vector<DataSplit> fold_splits(const std::vector<Sequence>& sequences, int folds, int min_frames);

}  // namespace switchdyn
