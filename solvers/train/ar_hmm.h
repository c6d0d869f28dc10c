#pragma once
// The state layer: an autoregressive HMM on the data's principal coordinates, whose states are
// the model's motion states.
//
// Why a layer of its own: the deep prior's transition densities do not tell behaviours apart
// frame by frame (one network per state follows the phases of a gait, not the gait, even when
// fitted to the true labels), while an affine AR(1) with a full noise covariance per state
// (Fox et al., 2011; the AR-HMM stage of keypoint-MoSeq, Weinreb et al., 2024) does
// (docs/results.md, "Motion states that segment"). Its posterior is therefore q(s): its
// evidence is the chain posterior's frame evidence (VariationalParams::state_evidence), the deep
// prior's per-state networks are fitted to those states, the switching network learns their
// transitions.
//
// Its likelihood has many poor local optima (a gait split into phases, two activities merged);
// they score lower than the behaviour-level optimum, which EM reaches from contiguous blocks of
// frames clustered by their pose and movement statistics: the fit tries several block lengths
// and keeps the highest likelihood.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "datasets/sequence.h"
#include "solvers/model/state_layer.h"

namespace switchdyn {

struct ArHmmOptions {
  int states = 2;
  double variance_share = 0.97;  // P: the fewest principal directions that explain this share...
  int max_dims = 10;             // ...at most this many
  std::vector<int> block_lengths = {15, 30, 60};  // frames per block of the starts tried
  int starts_per_length = 8;
  // > 1: the segments' expected length in frames (fit --segment-duration): a sticky prior on
  // the transitions, and starts from blocks of half, once and twice that length.
  double segment_frames = 0.0;
  int screening_iterations = 8;  // EM sweeps of every start
  int starts_kept = 3;           // the most likely starts after them, each continued for
  int iterations = 30;           // this many EM sweeps
  uint64_t seed = 0;
  // The starts' EM runs side by side on this many threads; the fit is the same on any number.
  int num_threads = 1;
};

struct ArHmmFit {
  ArHmm model;
  std::vector<RowMatrix> state_prob;  // per sequence, T x S posterior marginals
  double log_likelihood = 0.0;
};

// Fits the layer to normalised sequences (NaN = missing). InputError when there are fewer
// frames than states or no observed entry.
ArHmmFit fit_ar_hmm(const std::vector<const RowMatrix*>& normalised, const ArHmmOptions& options);

// The principal coordinates of each frame: the least-squares fit of its observed entries by
// the basis (ridge-regularised; a frame with nothing observed gets the previous frame's).
RowMatrix principal_coordinates(const ArHmm& layer, const RowMatrix& normalised);

// T x S: log N(u_t; A_s u_{t-1} + c_s, Q_s); row 0 (no previous frame) zero. Causal: row t
// reads frames t - 1 and t only.
RowMatrix ar_hmm_log_evidence(const ArHmm& layer, const RowMatrix& normalised);

}  // namespace switchdyn
