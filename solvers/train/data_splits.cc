#include "solvers/train/data_splits.h"

#include <algorithm>
#include <cmath>

#include "datasets/errors.h"

namespace switchdyn {
namespace {

void require_frames(const Sequence& s, int frames, int min_frames, const std::string& what) {
  if (frames < min_frames) {
    throw InputError((s.source.empty() ? s.name : s.source) + ": " + what + " leaves " + std::to_string(frames) +
                     " frames, fewer than the " + std::to_string(min_frames) + " a fit or test needs");
  }
}

}  // namespace

DataSplit holdout_split(const std::vector<Sequence>& sequences, double fraction, int min_frames) {
  if (!(fraction > 0.0 && fraction < 1.0)) throw InputError("--holdout: expected a fraction in (0, 1)");
  DataSplit split;
  split.name = "holdout";
  const int n = static_cast<int>(sequences.size());
  if (n >= 2) {
    const int held = std::clamp(static_cast<int>(std::lround(fraction * n)), 1, n - 1);
    split.train.assign(sequences.begin(), sequences.end() - held);
    split.test.assign(sequences.end() - held, sequences.end());
    return split;
  }
  const Sequence& s = sequences.front();
  const int frames = s.num_frames();
  const int held = static_cast<int>(std::lround(fraction * frames));
  require_frames(s, held, min_frames, "--holdout's held-out part");
  require_frames(s, frames - held, min_frames, "--holdout's training part");
  split.train.push_back(frames_of(s, 0, frames - held, ""));
  split.test.push_back(frames_of(s, frames - held, frames, "_heldout"));
  return split;
}

std::vector<DataSplit> fold_splits(const std::vector<Sequence>& sequences, int folds, int min_frames) {
  if (folds < 2) throw InputError("--folds: expected at least 2 folds");
  const int n = static_cast<int>(sequences.size());
  std::vector<DataSplit> splits(folds);
  for (int f = 0; f < folds; ++f) splits[f].name = "fold " + std::to_string(f + 1) + "/" + std::to_string(folds);
  if (n >= folds) {
    for (int i = 0; i < n; ++i) {
      for (int f = 0; f < folds; ++f) (i % folds == f ? splits[f].test : splits[f].train).push_back(sequences[i]);
    }
    return splits;
  }
  for (const Sequence& s : sequences) {
    const int frames = s.num_frames();
    for (int f = 0; f < folds; ++f) {
      const int begin = static_cast<int>(static_cast<long>(frames) * f / folds);
      const int end = static_cast<int>(static_cast<long>(frames) * (f + 1) / folds);
      require_frames(s, end - begin, min_frames, "--folds " + std::to_string(folds) + " (a block)");
      splits[f].test.push_back(frames_of(s, begin, end, "_block" + std::to_string(f + 1)));
      // The rest, as one or two training pieces; a piece too short to fit is left out.
      if (begin >= min_frames) splits[f].train.push_back(frames_of(s, 0, begin, "_before" + std::to_string(f + 1)));
      if (frames - end >= min_frames) splits[f].train.push_back(frames_of(s, end, frames, "_after" + std::to_string(f + 1)));
    }
  }
  return splits;
}

}  // namespace switchdyn
