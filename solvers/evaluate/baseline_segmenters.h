#pragma once
// Classical unsupervised segmenters of multichannel sequences, the baselines switchdyn's motion
// states are measured against: k-means on the frames, a Gaussian HMM on their principal
// components, and a sticky autoregressive HMM (the AR-HMM stage of keypoint-MoSeq, Weinreb et
// al. 2024, after the sticky HDP-HMM of Fox et al. 2011, here with a finite number of states).
//
// Every segmenter takes T x D sequences (NaN = missing), fills each channel's gaps by linear
// interpolation (the nearest value held at the ends), standardises each channel over all
// sequences (dropping channels that are never observed or constant) and returns one state path
// per sequence, values in [0, num_states). A zero-frame sequence gets an empty path. The result
// is deterministic for a seed. Throws InputError for num_states < 1, no frame at all, sequences
// with different channel counts, or an option out of range.

#include <cstdint>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct BaselineOptions {
  int num_states = 4;            // S
  int principal_components = 5;  // P: HMM features, capped at the informative channels
  uint64_t seed = 0;
  int restarts = 5;              // k-means seedings (k-means++); the lowest inertia is kept
  int iterations = 100;          // at most, for Lloyd's iterations and for EM
  double tolerance = 1e-4;       // EM stops when the log likelihood gains less than this per frame
  double covariance_ridge = 1e-4;  // added to every covariance, in units of the features' mean variance
  // sticky_ar_hmm only: the run length, in frames, the transition prior expects (its self-
  // transition 1 - 1/d, a geometric duration of mean d), with a weight equal to a typical state's
  // frames. Larger: longer segments. 0: no sticky prior (transitions from the counts alone).
  double expected_duration = 20.0;
};

using StatePaths = std::vector<std::vector<int>>;

// k-means (k-means++ seeding, options.restarts restarts) on the standardised frames.
StatePaths kmeans_frames(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options);

// HMM with one full-covariance Gaussian per state on the first P principal components of the
// standardised frames; Baum-Welch from the k-means partition of those components; Viterbi path.
StatePaths gaussian_hmm(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options);

// AR-HMM on the first P principal components z_t: in state s, z_t = A_s z_{t-1} + c_s + e_t with
// e_t ~ N(0, Q_s), Q_s full. Transition rows have a sticky Dirichlet prior; EM for its MAP
// estimate from the k-means partition of the standardised [z_t, z_t - z_{t-1}]; Viterbi path.
StatePaths sticky_ar_hmm(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options);

}  // namespace switchdyn
