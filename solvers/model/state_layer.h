#pragma once
// The state layer as a fitted model holds it (Model::state_layer): an autoregressive HMM on the
// data's principal coordinates. Why the model has one, and how it is fitted: solvers/train/ar_hmm.h.

#include <Eigen/Core>
#include <vector>

namespace switchdyn {

struct ArHmm {
  // Each channel is standardised, (x - centre) / scale, before it is projected, so that every
  // marker counts alike whatever the range of its motion.
  Eigen::VectorXd centre;  // D
  Eigen::VectorXd scale;   // D, > 0
  Eigen::MatrixXd basis;   // P x D, orthonormal rows: the principal directions
  // Per state: [A c] (P x (P + 1)), u_t = A u_{t-1} + c + e, e ~ N(0, L L^T) with L lower
  // triangular (P x P).
  std::vector<Eigen::MatrixXd> dynamics;
  std::vector<Eigen::MatrixXd> noise_factor;
  Eigen::MatrixXd transition;  // S x S, rows sum to 1 (used by the fit only)
  Eigen::VectorXd initial;     // S

  bool empty() const { return dynamics.empty(); }
  int num_states() const { return static_cast<int>(dynamics.size()); }
  int dims() const { return static_cast<int>(basis.rows()); }
};

}  // namespace switchdyn
