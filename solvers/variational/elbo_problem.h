#pragma once
// Assembles the negative ELBO of a set of sequences as one ceres::Problem: one
// ReconstructionCost per frame and channel group, one TransitionKlCost per frame and state,
// InitialLatentKlCost for the first max(lags) frames, and the categorical KL costs. The
// problem is built once per fit; the rounds rewrite the noise, q(s) and obs_sd buffers the
// costs point at, and hold one side of the parameters constant as the strategy asks.

#include <ceres/problem.h>

#include <memory>
#include <random>
#include <vector>

#include "ceres_model/frame_reconstruction_cost.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/gaussian_prior_cost.h"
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
  // Frames drawn for each state's transition-weight solve in a round (0: every frame). See
  // GenerativeProblems::sample_transition_frames.
  int transition_frames = 0;
  // Variational problems leave out the transition and switching terms of states whose q(s)
  // weight is below this (0: keep every term). Such a term's share of the objective and of its
  // gradient is at most its weight times a KL that q(s) (eq. 7) has already made large, while
  // its Gauss-Newton block costs as much as the main state's: with S = 4 and near one-hot
  // posteriors, three quarters of a frame's transition work.
  double min_state_weight = 0.0;
  // Learn p(s_0) and the prior of the first max(lags) latents. Off by default: fitted to a
  // handful of sequence starts they collapse onto those starts, and then inference on a new
  // sequence that starts elsewhere is dragged towards them. Held, they stay at their
  // data-driven initial values (the latents' marginal, the initial state frequencies).
  bool learn_initial_priors = false;
  // With transition_prior_sd > 0: each state's transition weights get the prior
  // N(transition_prior_centre, sd^2 I) in its generative solve (see FitOptions::state_prior_sd).
  std::vector<double> transition_prior_centre;
  double transition_prior_sd = 0.0;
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

// q_t(s) below which a state's transition term in a variational problem (q(z) solved, the model
// held) evaluates to zero, its network not run: the term moves q(z) by less than a millionth
// of what a state that holds the frame does, and with near one-hot q(s) the other states' terms
// were most of a solve's Jacobian rows (golf-sized: 4 states x 20 rows per frame). The problem
// is not rebuilt (unlike min_state_weight), so a state whose q_t(s) grows back counts again at
// the next evaluation. The ELBO itself (evaluate_elbo) keeps every term.
constexpr double kNegligibleStateWeight = 1e-6;

// The variational half of the ELBO of one sequence with every generative block held constant:
// what the alternating rounds and inference solve. Given the generative blocks, sequences do
// not interact, so each gets its own small banded problem (solved in parallel), and the
// reconstruction of a frame is one FrameReconstructionCost (O(K^2)) rather than D/3 blocks.
// Built once per fit; refresh_emission() after W, b or obs_sd change.
class VariationalProblem {
 public:
  VariationalProblem(GenerativeParams* params, const SequenceTerms& terms, const ElboProblemOptions& options);
  // One chunk [terms.first_free, terms.end) of a longer sequence, whose projections its owner
  // keeps (and refreshes): the frames' own terms, and the KL terms of the frames
  // [terms.end, coupled_end) after it that read the chunk's last frames through the lags, with
  // those frames held. Its solve is then an exact block-coordinate step on the sequence's ELBO.
  VariationalProblem(GenerativeParams* params, const SequenceTerms& terms, const ElboProblemOptions& options,
                     const FrameProjections& projections, int coupled_end);

  ceres::Problem& problem() { return *problem_; }
  void refresh_emission();
  // Before each round's solve, after q(s) changed: with options.min_state_weight > 0, rebuilds
  // the problem without the terms that q(s) gives less weight than that.
  void prepare_round();
  int num_frames() const { return end_ - terms_.first_free; }
  // How many times the Ceres problem was built (prepare_round may rebuild it): what a solver that
  // keeps the problem's layout checks.
  int builds() const { return builds_; }

 private:
  void build();
  void add_kl_terms(int t);

  GenerativeParams* params_;
  SequenceTerms terms_;
  ElboProblemOptions options_;
  int end_, coupled_end_;
  std::unique_ptr<FrameProjections> own_projections_;  // null for a chunk
  const FrameProjections* projections_;
  std::unique_ptr<ceres::Problem> problem_;
  int builds_ = 0;
};

// One state's transition-weight problem as its terms: the cost objects of the problem's residual
// blocks (owned by it), each with its parameter blocks, the weights last. What the
// transition-weight solver steps on (solvers/train/transition_weight_solver.h).
struct TransitionWeightTerms {
  std::vector<const TransitionKlCost*> costs;
  std::vector<std::vector<const double*>> blocks;
  const GaussianPriorCost* prior = nullptr;  // on the weights, or none
  double* weights = nullptr;
  int size = 0;  // of the weight block
};

// The generative half with every variational block held constant, split in the independent
// problems it falls into: one per state for its transition weights (the KL terms of that
// state only), one per previous state for its switching logits (eq. 2), and one for the
// initial priors when they are learnt. The emission is not here: given q(z) it is a linear
// least-squares problem solved in closed form (solve_emission).
class GenerativeProblems {
 public:
  GenerativeProblems(GenerativeParams* params, const std::vector<SequenceTerms>& sequences,
                     const ElboProblemOptions& options);

  int size() const { return static_cast<int>(problems_.size()); }
  ceres::Problem& problem(int i) { return *problems_[i]; }
  // Residual blocks of problem i: a rough cost measure, for scheduling.
  int num_residual_blocks(int i) const { return problems_[i]->NumResidualBlocks(); }
  // Problem i's terms where it is a state's transition-weight problem, else null.
  const TransitionWeightTerms* transition_terms(int i) const;

  // With options.transition_frames = M > 0 and more than 2M frames, rebuilds each state's
  // transition problem on M frames drawn by systematic sampling with probability q_t(s), each
  // weighted by the share of sum_t q_t(s) it stands for: an unbiased estimate of that state's
  // KL terms, so that the cost of a round's weight solve (a dense P x P Gauss-Newton matrix)
  // stops growing with the data. Otherwise rebuilds it on every frame with q_t(s) of at least
  // kThinningWeight, weighted by q_t(s) (the exact terms), and the lighter frames thinned (see
  // thin_transition_frames). Sampling takes one uniform draw per state from rng; thinning none.
  void sample_transition_frames(std::mt19937_64* rng);

  // Below this q_t(s), a frame's transition term in its state's weight solve is sampled.
  static constexpr double kThinningWeight = 0.01;

 private:
  struct FrameRef {
    const SequenceTerms* terms;
    int t;
  };
  ceres::Problem* add_problem();
  bool samples_frames() const;  // more than twice options_.transition_frames (> 0) frames
  void add_transition_term(ceres::Problem* problem, const FrameRef& frame, int state, const double* weight,
                           TransitionWeightTerms* terms);
  void hold_variational(ceres::Problem* problem, const SequenceTerms& terms);
  void add_transition_prior(ceres::Problem* problem, int state, TransitionWeightTerms* terms);
  // Replaces state's transition problem (and its terms) by `problem`, whose terms point at `weights`.
  void replace_transition_problem(int state, std::unique_ptr<ceres::Problem> problem, TransitionWeightTerms terms,
                                  std::vector<double> weights);
  void thin_transition_frames(int state, double u);

  GenerativeParams* params_;
  ElboProblemOptions options_;
  std::vector<SequenceTerms> sequences_;
  std::vector<FrameRef> transition_frames_;  // every frame with transition terms
  std::vector<std::unique_ptr<ceres::Problem>> problems_;
  std::vector<int> transition_problem_;  // per state: its index in problems_ (-1: none)
  std::vector<std::vector<double>> sampled_weights_;  // per state: weights the sampled terms point at
  std::vector<TransitionWeightTerms> transition_terms_;  // per state
};

// Closed-form maximiser of the reconstruction term over W and b given q(z): per channel d,
// weighted least squares over the frames where d is observed,
//   [W_d b_d] = (sum_t [m_t;1][m_t;1]^T + diag(sum_t v_t, 0))^{-1} sum_t x_td [m_t;1],
// the exact optimum of what the LM solve of the emission blocks approaches (obs_sd cancels).
void solve_emission(const std::vector<SequenceTerms>& sequences, GenerativeParams* params);

}  // namespace switchdyn
