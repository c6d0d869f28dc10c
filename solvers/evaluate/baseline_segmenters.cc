#include "solvers/evaluate/baseline_segmenters.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "datasets/errors.h"
#include "solvers/evaluate/frame_features.h"
#include "solvers/variational/hmm_chain.h"
#include "solvers/evaluate/kmeans.h"

namespace switchdyn {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;
// Ridge on the AR regression's normal equations, relative to the state's weight: keeps them
// solvable when a state's frames do not span every direction.
constexpr double kRegressionRidge = 1e-6;
// Mean run length, in frames, of the random starts of the AR-HMM when no duration is expected.
constexpr double kDefaultRunForStarts = 20.0;

void validate(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& o) {
  if (o.num_states < 1) throw InputError("baseline segmenter: num_states must be >= 1, got " + std::to_string(o.num_states));
  if (o.principal_components < 1 || o.restarts < 1 || o.iterations < 1) {
    throw InputError("baseline segmenter: principal_components, restarts and iterations must be >= 1");
  }
  if (!(o.expected_duration == 0.0 || o.expected_duration > 1.0)) {
    throw InputError("baseline segmenter: expected_duration must be 0 (not sticky) or > 1 frame, got " +
                     std::to_string(o.expected_duration));
  }
  long frames = 0;
  for (const RowMatrix* s : sequences) {
    if (s->cols() != sequences.front()->cols()) {
      throw InputError("baseline segmenter: sequences have " + std::to_string(sequences.front()->cols()) + " and " +
                       std::to_string(s->cols()) + " channels");
    }
    frames += s->rows();
  }
  if (frames == 0) throw InputError("baseline segmenter: no frames");
}

// Stacked per-frame labels cut back into one path per sequence.
StatePaths split_paths(const std::vector<int>& labels, const StackedFrames& frames) {
  StatePaths paths;
  for (int i = 0; i < frames.num_sequences(); ++i) {
    paths.emplace_back(labels.begin() + frames.begin[i], labels.begin() + frames.begin[i + 1]);
  }
  return paths;
}

KMeansResult cluster(const RowMatrix& points, const BaselineOptions& o) {
  return kmeans(points, KMeansOptions{o.num_states, o.restarts, o.iterations, o.seed});
}

// The principal component scores, stacked the same way as the frames.
StackedFrames principal_features(const StackedFrames& standardized, int count) {
  StackedFrames out = standardized;
  out.values = principal_component_scores(standardized.values, count);  // columns have mean 0 already
  return out;
}

// ---- Emissions ----------------------------------------------------------------------------

// log N(r; 0, L L^T) of each row r of residuals (M x P).
Eigen::VectorXd gaussian_log_density(const RowMatrix& residuals, const Eigen::LLT<Eigen::MatrixXd>& covariance) {
  const Eigen::MatrixXd whitened = covariance.matrixL().solve(residuals.transpose());
  const double log_det = 2.0 * covariance.matrixLLT().diagonal().array().log().sum();
  const double constant = -0.5 * (residuals.cols() * kLog2Pi + log_det);
  return (constant - 0.5 * whitened.colwise().squaredNorm().array()).matrix().transpose();
}

// Weighted covariance of the residual rows plus ridge I, factorised.
Eigen::LLT<Eigen::MatrixXd> weighted_covariance(const RowMatrix& residuals, const Eigen::VectorXd& weight, double ridge) {
  Eigen::MatrixXd covariance = residuals.transpose() * weight.asDiagonal() * residuals / weight.sum();
  covariance.diagonal().array() += ridge;
  return Eigen::LLT<Eigen::MatrixXd>(covariance);
}

// Ridge in the features' units: `relative` times their mean variance (1 when they have none).
double absolute_ridge(const RowMatrix& features, double relative) {
  const double mean_variance = features.colwise().squaredNorm().sum() / std::max<double>(features.size(), 1.0);
  return relative * (mean_variance > 0.0 ? mean_variance : 1.0);
}

// The weights of one state, or all ones when the state holds too little weight to fit its own
// parameters (it then restarts from the fit to all frames rather than from a singular one).
Eigen::VectorXd state_weights(const RowMatrix& state_prob, int s, double least) {
  const Eigen::VectorXd w = state_prob.col(s);
  return w.sum() >= least ? w : Eigen::VectorXd::Ones(w.size());
}

// One Gaussian N(mu_s, Sigma_s) per state over the stacked feature rows.
class GaussianEmission {
 public:
  GaussianEmission(const StackedFrames& features, double ridge) : features_(&features), ridge_(ridge) {}

  void fit(const RowMatrix& state_prob) {
    mean_.clear();
    covariance_.clear();
    const RowMatrix& x = features_->values;
    for (int s = 0; s < state_prob.cols(); ++s) {
      const Eigen::VectorXd w = state_weights(state_prob, s, x.cols() + 1.0);
      mean_.push_back((x.transpose() * w / w.sum()).transpose());
      covariance_.push_back(weighted_covariance(x.rowwise() - mean_.back(), w, ridge_));
    }
  }

  RowMatrix log_evidence(int sequence) const {
    const RowMatrix x = features_->rows_of(sequence);
    RowMatrix out(x.rows(), mean_.size());
    for (size_t s = 0; s < mean_.size(); ++s) {
      out.col(s) = gaussian_log_density(x.rowwise() - mean_[s], covariance_[s]);
    }
    return out;
  }

 private:
  const StackedFrames* features_;
  double ridge_;
  std::vector<Eigen::RowVectorXd> mean_;
  std::vector<Eigen::LLT<Eigen::MatrixXd>> covariance_;
};

// Per state an affine AR(1), z_t = A_s z_{t-1} + c_s + N(0, Q_s), over every pair of
// consecutive frames within a sequence. The first frame of a sequence has no predecessor and
// the same evidence (0) under every state.
class AutoregressiveEmission {
 public:
  AutoregressiveEmission(const StackedFrames& features, double ridge) : features_(&features), ridge_(ridge) {
    build_pairs();
  }

  void fit(const RowMatrix& state_prob) {
    weights_.clear();
    noise_.clear();
    const RowMatrix target_prob = rows_at(state_prob, target_frame_);
    for (int s = 0; s < state_prob.cols(); ++s) {
      const Eigen::VectorXd w = state_weights(target_prob, s, 2.0 * lagged_.cols());
      Eigen::MatrixXd normal = lagged_.transpose() * w.asDiagonal() * lagged_;
      normal.diagonal().array() += kRegressionRidge * w.sum();
      weights_.push_back(normal.ldlt().solve(lagged_.transpose() * w.asDiagonal() * next_));  // [A_s^T; c_s^T]
      noise_.push_back(weighted_covariance(next_ - lagged_ * weights_.back(), w, ridge_));
    }
  }

  RowMatrix log_evidence(int sequence) const {
    const long first = pair_begin_[sequence], count = pair_begin_[sequence + 1] - first;
    RowMatrix out = RowMatrix::Zero(features_->length(sequence), weights_.size());
    for (size_t s = 0; s < weights_.size() && count > 0; ++s) {
      const RowMatrix residual = next_.middleRows(first, count) - lagged_.middleRows(first, count) * weights_[s];
      out.col(s).tail(count) = gaussian_log_density(residual, noise_[s]);
    }
    return out;
  }

 private:
  // lagged_ rows [z_{t-1}, 1], next_ rows z_t, target_frame_ the stacked index of t.
  void build_pairs() {
    const RowMatrix& z = features_->values;
    pair_begin_.assign(1, 0);
    for (int i = 0; i < features_->num_sequences(); ++i) {
      for (long t = features_->begin[i] + 1; t < features_->begin[i + 1]; ++t) target_frame_.push_back(t);
      pair_begin_.push_back(static_cast<long>(target_frame_.size()));
    }
    const long pairs = static_cast<long>(target_frame_.size());
    lagged_.resize(pairs, z.cols() + 1);
    next_.resize(pairs, z.cols());
    for (long m = 0; m < pairs; ++m) {
      lagged_.row(m) << z.row(target_frame_[m] - 1), 1.0;
      next_.row(m) = z.row(target_frame_[m]);
    }
  }

  static RowMatrix rows_at(const RowMatrix& m, const std::vector<long>& rows) {
    RowMatrix out(rows.size(), m.cols());
    for (size_t r = 0; r < rows.size(); ++r) out.row(r) = m.row(rows[r]);
    return out;
  }

  const StackedFrames* features_;
  double ridge_;
  RowMatrix lagged_, next_;
  std::vector<long> target_frame_, pair_begin_;
  std::vector<Eigen::MatrixXd> weights_;
  std::vector<Eigen::LLT<Eigen::MatrixXd>> noise_;
};

// ---- Baum-Welch over all sequences ----------------------------------------------------------

// Expected sufficient statistics of the state chain, summed over sequences.
struct Expectations {
  RowMatrix state_prob;               // N x S, stacked like the frames
  Eigen::MatrixXd transition_counts;  // S x S
  Eigen::VectorXd initial_counts;     // S
  double log_likelihood = 0.0;
};

// A hard partition as expectations: one-hot states, counted transitions.
Expectations from_labels(const std::vector<int>& labels, const StackedFrames& frames, int states) {
  Expectations e{RowMatrix::Zero(labels.size(), states), Eigen::MatrixXd::Zero(states, states),
                 Eigen::VectorXd::Zero(states)};
  for (size_t t = 0; t < labels.size(); ++t) e.state_prob(t, labels[t]) = 1.0;
  for (int i = 0; i < frames.num_sequences(); ++i) {
    if (frames.length(i) == 0) continue;
    e.initial_counts(labels[frames.begin[i]]) += 1.0;
    for (long t = frames.begin[i] + 1; t < frames.begin[i + 1]; ++t) e.transition_counts(labels[t - 1], labels[t]) += 1.0;
  }
  return e;
}

// Dirichlet pseudo-counts of each transition row: alpha on every entry, kappa more on the
// diagonal (Fox et al. 2011, eq. 5, finite). The estimate is the row of counts + pseudo-counts,
// normalised (the MAP of a Dirichlet(alpha + 1, ..., alpha + kappa + 1) prior).
struct TransitionPrior {
  double alpha = 1.0;
  double kappa = 0.0;
};

// The mapping from an expected duration d: the prior alone has self-transition
// (alpha + kappa) / (S alpha + kappa) = 1 - 1/d, i.e. geometric runs of mean d frames, and total
// weight S alpha + kappa = n, the frames of a typical state (all frames / S). So
//   alpha = n / (d (S - 1)),   kappa = n (1 - 1/d) - alpha.
// Weighing as much as a state's own counts keeps the stickiness effective at any recording
// length (a fixed kappa fades as frames accumulate; keypoint-MoSeq's kappa is tuned in the
// 10^4..10^6 range for the same reason). d = 0 (or one state): Laplace's alpha = 1, no kappa.
TransitionPrior sticky_prior(double expected_duration, long frames, int states) {
  if (expected_duration == 0.0 || states == 1) return TransitionPrior{};
  const double typical_state_frames = static_cast<double>(frames) / states;
  const double alpha = typical_state_frames / (expected_duration * (states - 1));
  return TransitionPrior{alpha, typical_state_frames * (1.0 - 1.0 / expected_duration) - alpha};
}

MarkovChain map_chain(const Expectations& e, const TransitionPrior& prior) {
  Eigen::MatrixXd rows = e.transition_counts.array() + prior.alpha;
  rows.diagonal().array() += prior.kappa;
  const Eigen::VectorXd initial = e.initial_counts.array() + 1.0;
  MarkovChain chain;
  chain.log_initial = (initial / initial.sum()).array().log();
  chain.log_transition = (rows.array().colwise() / rows.rowwise().sum().array()).log();
  return chain;
}

template <typename Emission>
Expectations expectations(const StackedFrames& frames, const Emission& emission, const MarkovChain& chain) {
  const int states = chain.num_states();
  Expectations e{RowMatrix::Zero(frames.values.rows(), states), Eigen::MatrixXd::Zero(states, states),
                 Eigen::VectorXd::Zero(states)};
  for (int i = 0; i < frames.num_sequences(); ++i) {
    if (frames.length(i) == 0) continue;
    const ChainExpectations one = forward_backward(chain, emission.log_evidence(i));
    e.state_prob.middleRows(frames.begin[i], frames.length(i)) = one.state_prob;
    e.transition_counts += one.transition_counts;
    e.initial_counts += one.state_prob.row(0).transpose();
    e.log_likelihood += one.log_likelihood;
  }
  return e;
}

// log p(P) of the transition rows under the prior, up to a constant: the MAP objective's other term.
double log_prior(const MarkovChain& chain, const TransitionPrior& prior) {
  return prior.alpha * chain.log_transition.sum() + prior.kappa * chain.log_transition.diagonal().sum();
}

template <typename Emission>
struct FittedHmm {
  Emission emission;
  MarkovChain chain;
  double log_posterior = -std::numeric_limits<double>::infinity();
};

// EM from a hard partition: M-step (emission and chain), E-step (forward-backward), until the
// log likelihood gains less than tolerance per frame.
template <typename Emission>
FittedHmm<Emission> baum_welch(const StackedFrames& frames, Emission emission, const std::vector<int>& start,
                               const TransitionPrior& prior, const BaselineOptions& o) {
  Expectations e = from_labels(start, frames, o.num_states);
  FittedHmm<Emission> fit{emission, MarkovChain{}};
  double previous = -std::numeric_limits<double>::infinity();
  const double least_gain = o.tolerance * static_cast<double>(frames.values.rows());
  for (int it = 0; it < o.iterations; ++it) {
    fit.emission.fit(e.state_prob);
    fit.chain = map_chain(e, prior);
    e = expectations(frames, fit.emission, fit.chain);
    if (e.log_likelihood - previous < least_gain) break;
    previous = e.log_likelihood;
  }
  fit.log_posterior = e.log_likelihood + log_prior(fit.chain, prior);
  return fit;
}

// The Viterbi path of every sequence under a fit.
template <typename Emission>
StatePaths viterbi_paths(const StackedFrames& frames, const FittedHmm<Emission>& fit) {
  StatePaths paths;
  for (int i = 0; i < frames.num_sequences(); ++i) {
    paths.push_back(frames.length(i) == 0 ? std::vector<int>{} : viterbi_path(fit.chain, fit.emission.log_evidence(i)));
  }
  return paths;
}

// Runs of geometric length (mean `mean_run` frames), each in a uniformly drawn state: a start
// that, unlike any partition of single frames, gives each state whole stretches of dynamics.
std::vector<int> random_runs(long frames, int states, double mean_run, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> state(0, states - 1);
  std::bernoulli_distribution run_ends(1.0 / mean_run);
  std::vector<int> labels(frames);
  int current = state(rng);
  for (long t = 0; t < frames; ++t) {
    if (run_ends(rng)) current = state(rng);
    labels[t] = current;
  }
  return labels;
}

// Every frame in state 0: what is left to say when no channel varies.
StatePaths single_state(const StackedFrames& frames) {
  return split_paths(std::vector<int>(frames.values.rows(), 0), frames);
}

// A block of columns scaled to unit mean variance: the block weighs as a whole, its columns keep
// their relative sizes (scaling each trailing, noise-only component up to unit variance would let
// the noise decide the partition).
void standardize_block(RowMatrix* block_owner, long first_column, long columns) {
  auto block = block_owner->middleCols(first_column, columns);
  block.rowwise() -= block.colwise().mean();
  const double mean_variance = block.squaredNorm() / std::max<double>(block.size(), 1.0);
  if (mean_variance > 0.0) block /= std::sqrt(mean_variance);
}

// [z_t, z_t - z_{t-1}] per frame (the first frame of a sequence takes its successor's
// velocity, or 0 alone), positions and velocities each standardised as a block, so that the
// two weigh alike in the k-means start.
RowMatrix positions_and_velocities(const StackedFrames& z) {
  const long p = z.values.cols();
  RowMatrix out(z.values.rows(), 2 * p);
  for (int i = 0; i < z.num_sequences(); ++i) {
    const long b = z.begin[i], n = z.length(i);
    if (n == 0) continue;
    out.block(b, 0, n, p) = z.rows_of(i);
    auto velocity = out.block(b, p, n, p);
    velocity.setZero();
    if (n < 2) continue;
    velocity.bottomRows(n - 1) = z.values.middleRows(b + 1, n - 1) - z.values.middleRows(b, n - 1);
    velocity.row(0) = velocity.row(1);
  }
  standardize_block(&out, 0, p);
  standardize_block(&out, p, p);
  return out;
}

}  // namespace

StatePaths kmeans_frames(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options) {
  validate(sequences, options);
  const StackedFrames frames = standardized_frames(sequences);
  if (frames.values.cols() == 0) return single_state(frames);
  return split_paths(cluster(frames.values, options).labels, frames);
}

StatePaths gaussian_hmm(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options) {
  validate(sequences, options);
  const StackedFrames frames = standardized_frames(sequences);
  if (frames.values.cols() == 0) return single_state(frames);
  const StackedFrames z = principal_features(frames, options.principal_components);
  const GaussianEmission emission(z, absolute_ridge(z.values, options.covariance_ridge));
  return viterbi_paths(z, baum_welch(z, emission, cluster(z.values, options).labels, TransitionPrior{}, options));
}

// EM from the k-means partition of [z_t, z_t - z_{t-1}] and from restarts - 1 random runs; the
// fit with the highest log posterior wins. The extra starts are there because k-means can only
// split positions and velocities into regions: two rotations of one radius make concentric
// rings of velocities, which k-means cuts by phase, and the affine AR (its intercept fits a
// half-plane) is content to stay in that partition.
StatePaths sticky_ar_hmm(const std::vector<const RowMatrix*>& sequences, const BaselineOptions& options) {
  validate(sequences, options);
  const StackedFrames frames = standardized_frames(sequences);
  if (frames.values.cols() == 0) return single_state(frames);
  const StackedFrames z = principal_features(frames, options.principal_components);
  const AutoregressiveEmission emission(z, absolute_ridge(z.values, options.covariance_ridge));
  const TransitionPrior prior = sticky_prior(options.expected_duration, z.values.rows(), options.num_states);
  auto best = baum_welch(z, emission, cluster(positions_and_velocities(z), options).labels, prior, options);
  std::mt19937_64 rng(options.seed);
  const double mean_run = options.expected_duration > 0.0 ? options.expected_duration : kDefaultRunForStarts;
  for (int r = 1; r < options.restarts; ++r) {
    auto fit = baum_welch(z, emission, random_runs(z.values.rows(), options.num_states, mean_run, rng), prior, options);
    if (fit.log_posterior > best.log_posterior) best = std::move(fit);
  }
  return viterbi_paths(z, best);
}

}  // namespace switchdyn
