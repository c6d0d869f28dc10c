#pragma once
// The model's parameter blocks. Every array here is a Ceres parameter block: generative
// weights in GenerativeParams, per-frame variational means and log-scales in
// VariationalParams (rows of row-major matrices, so each frame is one contiguous block).

#include <Eigen/Core>
#include <vector>

#include "ceres_model/model_config.h"
#include "datasets/sequence.h"

namespace switchdyn {

class TransitionLayout;  // ceres_model/transition.h

struct GenerativeParams {
  ModelConfig config;
  int num_channels = 0;  // D
  // Emission x_t ~ N(W z_t + b, obs_sd^2 I), split in channel groups: group g covers channels
  // [group_begin[g], group_begin[g+1]) and holds its rows of W (row-major, n x K) then b (n).
  std::vector<int> group_begin;
  std::vector<std::vector<double>> emission;
  double obs_sd = 1.0;  // updated in closed form between solves, not a Ceres block
  // Per state: the transition weights, laid out by TransitionLayout.
  std::vector<std::vector<double>> transition;
  // Per previous state s': Phi_{s'} (S x K, row-major) and c_{s'} (S) of eq. 2.
  std::vector<std::vector<double>> switch_weights;
  std::vector<std::vector<double>> switch_bias;
  std::vector<double> initial_state_logits;  // S
  // Prior of the first max(lags) latents: per frame, mean (K) then log sd (K).
  std::vector<std::vector<double>> initial_latent;

  // Allocates every block with zeros for the given shape.
  static GenerativeParams zeros(const ModelConfig& config, int num_channels);

  int num_groups() const { return static_cast<int>(emission.size()); }
  int group_size(int g) const { return group_begin[g + 1] - group_begin[g]; }
  Eigen::MatrixXd emission_matrix() const;  // W, D x K
  Eigen::VectorXd emission_bias() const;    // b, D
  void set_emission(const Eigen::MatrixXd& w, const Eigen::VectorXd& b);
  TransitionLayout layout() const;
};

// Mean-field posterior of one sequence: q(z_t) = N(mean_t, diag exp(2 log_sd_t)) and q(s_t).
struct VariationalParams {
  RowMatrix mean;        // T x K
  RowMatrix log_sd;      // T x K
  RowMatrix state_prob;  // T x S, rows sum to 1
  // T x (S * S) when q(s) is a Markov chain (StatePosterior::kChain): row t, entries
  // [s' * S, s' * S + S) hold q(s_t | s_{t-1} = s'). Empty under the mean-field posterior,
  // where q(s_t | s_{t-1}) is q(s_t) itself (see state_given_previous()).
  RowMatrix state_transition;
  // T x S log evidence of each state at each frame from the model's state layer (solvers/train/ar_hmm.h),
  // fixed by the data; when present, q(s) weighs it instead of the transition densities. Not a
  // Ceres block.
  RowMatrix state_evidence;

  int num_frames() const { return static_cast<int>(mean.rows()); }
  // q(s_t | s_{t-1} = from), S values: a row of state_transition, or q(s_t) when that is empty.
  const double* state_given_previous(int t, int from) const {
    if (state_transition.size() == 0) return state_prob.row(t).data();
    return state_transition.row(t).data() + static_cast<long>(from) * state_prob.cols();
  }
};

}  // namespace switchdyn
