#pragma once
// Reconstruction term of the ELBO for one whole frame under a fixed emission, the form the
// variational solves use (generative blocks held): with y = (x_o - b_o) / sd and A = W_o / sd
// over the frame's observed channels o, and G = A^T A,
//   ||y - A z||^2 = (z - z^)^T G (z - z^) + c,   z^ = G^+ A^T y,   c = ||y||^2 - y^T A z^,
// so the D-channel residual collapses to K residuals U (z - z^) (U^T U = G) plus one constant
// residual sqrt(c), and the variance part sum_k v_k ||A_k||^2 to K residuals e^{ls_k} sqrt(G_kk).
// 0.5 * sum r^2 equals that of the per-channel-group ReconstructionCost blocks of the frame;
// the cost per evaluation is O(K^2) instead of O(D K).
// Parameter blocks: [mean_t (K), log_sd_t (K)]. Analytic Jacobians.

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// Per-frame projections of one sequence onto the emission, recomputed (in place: the costs
// point into these buffers) whenever W, b or sd change.
class FrameProjections {
 public:
  // Frames with missing entries get their own factor; fully observed ones share one.
  FrameProjections(const RowMatrix& data, int latent_dim);
  // w (D x K), b (D), sd: the emission the variational solve holds.
  void update(const Eigen::MatrixXd& w, const Eigen::VectorXd& b, double sd);

  const double* factor(int t) const { return factors_.row(factor_of_[t]).data(); }         // U, K x K row-major
  const double* column_norm(int t) const { return norms_.row(factor_of_[t]).data(); }      // sqrt(diag G)
  const double* target(int t) const { return targets_.row(t).data(); }                    // z^
  const double* constant(int t) const { return &constants_(t); }                          // c

 private:
  const RowMatrix& data_;
  int k_;
  std::vector<int> factor_of_;  // 0: the shared fully observed factor; i > 0: frame's own
  std::vector<int> own_frame_;  // frame of factor i (i > 0)
  RowMatrix factors_, norms_, targets_;
  Eigen::VectorXd constants_;
};

class FrameReconstructionCost : public ceres::CostFunction {
 public:
  // noise: eps_t (K), for the sampled estimator (z = m + e^{ls} eps), or nullptr for the exact
  // expectation. Every pointer is read at each evaluation.
  FrameReconstructionCost(const FrameProjections& projections, int t, int latent_dim, const double* noise);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const FrameProjections& projections_;
  int t_, k_;
  const double* noise_;
};

}  // namespace switchdyn
