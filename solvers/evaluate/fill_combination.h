#pragma once
// Averaging several gap fills (model averaging, as Tits, Tilmanne and Dutoit, PLoS ONE 2018, do
// for motion-capture recovery) with weights learnt on the recording itself: further gaps are
// hidden in its observed entries, every candidate fills them, and per gap length the weights
// (non-negative, summing to one) are those whose average fills them with the least absolute
// error, among the candidates within twice the best one's error (fill_combination.cc). Each
// candidate's strength depends on the gap's length (a spline is hard to beat over a few frames,
// the other markers carry the longer gaps), hence weights by length.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// At each missing entry, the length in frames of the run of missing frames of its channel that
// holds it; 0 at observed entries.
RowMatrix missing_run_lengths(const RowMatrix& data);

// At each missing entry, a b / (a + b) for an entry a and b frames from the observed frames either
// side of its gap (a alone where only one side is observed; the run's length where neither): the
// variance of a Brownian bridge pinned at the gap's edges, per unit step variance. 0 where observed.
RowMatrix bridge_variance(const RowMatrix& data);

// The gap lengths the gap-filling tables report by, in seconds: [0.1, 0.5), [0.5, 1), [1, 2].
struct GapLengthBin {
  double from_s, to_s;
  std::string label() const;  // "0.1-0.5 s"
};
inline constexpr GapLengthBin kGapLengthBins[] = {{0.1, 0.5}, {0.5, 1.0}, {1.0, 2.0}};

// `truth` (NaN where not scored) less the entries whose run of missing frames in `gappy` is not
// within the bin (the last bin includes its upper end); frame_rate in frames per second.
RowMatrix truth_in_gap_bin(const RowMatrix& truth, const RowMatrix& gappy, double frame_rate, const GapLengthBin& bin);

struct FillWeights {
  // Gap lengths in frames at which a bin ends: bin i holds runs shorter than upper_lengths[i],
  // the last bin everything longer.
  std::vector<double> upper_lengths;
  std::vector<Eigen::VectorXd> weights;  // per bin, one per candidate
  // Per bin, the squared error of the average per unit of bridge_variance on the validation
  // entries: the fill's sd is sqrt(error_per_bridge * bridge_variance).
  std::vector<double> error_per_bridge;
  long validation_entries = 0;  // the entries the weights were fitted on
};

// Weights from the validation entries: `truth` holds the hidden values (NaN elsewhere),
// `candidates` each candidate's fill of the data they were hidden from (`gappy`), all of one shape
// (std::invalid_argument otherwise). A bin with
// fewer than min_entries validation entries takes the weights fitted on all of them. A candidate
// without a value on more than half of the validation entries gets no weight.
FillWeights fit_fill_weights(const RowMatrix& truth, const RowMatrix& gappy, const std::vector<RowMatrix>& candidates,
                             std::vector<double> upper_lengths, long min_entries = 50);

// The weighted average of the candidates at the missing entries of `data` (observed entries as
// they are), and its sd (0 where observed). A candidate's NaN entry leaves that entry to the
// others, their weights rescaled.
struct CombinedFill {
  RowMatrix mean, sd;
};
CombinedFill combine_fills(const RowMatrix& data, const std::vector<RowMatrix>& candidates, const FillWeights& weights);

}  // namespace switchdyn
