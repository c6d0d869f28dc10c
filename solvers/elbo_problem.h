#pragma once
// Assembles the negative ELBO of a set of sequences as one ceres::Problem: one
// ReconstructionCost per frame and channel group, one TransitionKlCost per frame and state,
// InitialLatentKlCost for the first max(lags) frames, and the categorical KL costs. The
// problem is built once per fit; the rounds rewrite the noise, q(s) and obs_sd buffers the
// costs point at, and hold one side of the parameters constant as the strategy asks.

#include <ceres/problem.h>

#include <memory>
#include <vector>

#include "ceres_model/parameters.h"

namespace switchdyn {

struct SequenceTerms {
  const RowMatrix* data = nullptr;            // normalised T x D, NaN = missing
  VariationalParams* posterior = nullptr;     // its blocks are optimised in place
  const RowMatrix* noise = nullptr;           // T x K reparameterisation noise of the round
  int first_free = 0;  // frames before this are context, held constant (filtered protocol)
  int end = -1;        // frames [first_free, end) get terms; -1 = to the last frame
};

struct ElboProblemOptions {
  double kl_weight = 1.0;               // beta on every KL term (1 = the true ELBO)
  bool sampled_reconstruction = false;  // reparameterised sample instead of the exact expectation
  // Learn p(s_0) and the prior of the first max(lags) latents. Off by default: fitted to a
  // handful of sequence starts they collapse onto those starts, and then inference on a new
  // sequence that starts elsewhere is dragged towards them. Held, they stay at their
  // data-driven initial values (the latents' marginal, the initial state frequencies).
  bool learn_initial_priors = false;
};

class ElboProblem {
 public:
  ElboProblem(GenerativeParams* params, const std::vector<SequenceTerms>& sequences, const ElboProblemOptions& options);

  ceres::Problem& problem() { return *problem_; }
  void hold_generative(bool constant);
  void hold_variational(bool constant);
  int num_generative_parameters() const;
  int num_variational_parameters() const;

 private:
  void add_sequence(const SequenceTerms& terms);
  void add_reconstruction(const SequenceTerms& terms, int t);
  void add_latent_kl(const SequenceTerms& terms, int t);
  void add_state_kl(const SequenceTerms& terms, int t);
  void set_constant(const std::vector<double*>& blocks, bool constant);

  GenerativeParams* params_;
  ElboProblemOptions options_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<double*> generative_blocks_;
  std::vector<double*> variational_blocks_;  // only the free frames
};

}  // namespace switchdyn
