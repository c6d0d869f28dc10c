#pragma once
// Inference in a hidden Markov chain with fixed transition probabilities, given each frame's
// log evidence log p(x_t | s_t = s): the scaled forward-backward pass of Baum-Welch and the
// Viterbi path (Rabiner 1989, sections III.A-C). Shared by the baseline segmenters' HMMs; the
// switching model's own chain (solvers/variational/state_posterior.h) has transitions that depend on the
// latent, so it keeps its own sweep.

#include <Eigen/Core>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct MarkovChain {
  Eigen::VectorXd log_initial;     // S: log p(s_0)
  Eigen::MatrixXd log_transition;  // S x S: (i, j) = log p(s_t = j | s_{t-1} = i)
  int num_states() const { return static_cast<int>(log_initial.size()); }
};

// What the E-step of Baum-Welch needs from one sequence.
struct ChainExpectations {
  RowMatrix state_prob;               // T x S: p(s_t | x_{0:T-1})
  Eigen::MatrixXd transition_counts;  // S x S: sum_t p(s_{t-1} = i, s_t = j | x)
  double log_likelihood = 0.0;        // log p(x_{0:T-1})
};

// log_evidence is T x S (T >= 1, finite). Each frame's evidence is exponentiated relative to
// its maximum and the forward messages are renormalised frame by frame (the scaling
// coefficients c_t of Rabiner's eq. 91), so nothing underflows however long the sequence.
ChainExpectations forward_backward(const MarkovChain& chain, const RowMatrix& log_evidence);

// argmax over state paths of log p(s_0) + sum_t log p(s_t | s_{t-1}) + sum_t log_evidence(t, s_t).
std::vector<int> viterbi_path(const MarkovChain& chain, const RowMatrix& log_evidence);

}  // namespace switchdyn
