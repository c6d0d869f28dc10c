#include "solvers/train/ar_hmm.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "datasets/errors.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/variational/hmm_chain.h"
#include "solvers/evaluate/kmeans.h"
#include "solvers/runtime/parallel.h"

namespace switchdyn {
namespace {

constexpr double kRidge = 1e-3;  // of the regressions and noise covariances, in units of the coordinates' variance

// Principal directions of the standardised frames (gaps filled channel by channel; a channel
// never observed, or constant, has scale 1 and counts as its centre).
void fit_principal_directions(const std::vector<const RowMatrix*>& data, const ArHmmOptions& options, ArHmm* layer) {
  const long d = data.front()->cols();
  std::vector<RowMatrix> filled;
  long frames = 0;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  for (const RowMatrix* x : data) {
    filled.push_back(fill_linear(*x).unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; }));
    sum += filled.back().colwise().sum().transpose();
    frames += x->rows();
  }
  layer->centre = sum / static_cast<double>(frames);
  Eigen::VectorXd squares = Eigen::VectorXd::Zero(d);
  for (const RowMatrix& x : filled) squares += (x.rowwise() - layer->centre.transpose()).colwise().squaredNorm().transpose();
  layer->scale = (squares / static_cast<double>(frames)).cwiseSqrt();
  for (long c = 0; c < d; ++c) {
    if (!(layer->scale(c) > 1e-12 * std::max(1.0, std::abs(layer->centre(c))))) layer->scale(c) = 1.0;
  }
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(d, d);
  for (const RowMatrix& x : filled) {
    const Eigen::MatrixXd standard = (x.rowwise() - layer->centre.transpose()).array().rowwise() / layer->scale.transpose().array();
    covariance += standard.transpose() * standard;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance / static_cast<double>(frames));
  const Eigen::VectorXd values = eigen.eigenvalues().reverse().cwiseMax(0.0);
  const double total = std::max(values.sum(), std::numeric_limits<double>::min());
  int p = 1;
  for (double explained = values(0); p < std::min<long>(options.max_dims, d) && explained < options.variance_share * total; ++p) {
    explained += values(p);
  }
  layer->basis = eigen.eigenvectors().rowwise().reverse().leftCols(p).transpose();
}

// [u_{t-1} 1] for frames t >= 1 (rows t - 1): the regressors of every state's AR(1).
Eigen::MatrixXd regressors(const RowMatrix& u) {
  Eigen::MatrixXd x(std::max<long>(u.rows() - 1, 0), u.cols() + 1);
  if (u.rows() < 2) return x;
  x.leftCols(u.cols()) = u.topRows(u.rows() - 1);
  x.col(u.cols()).setOnes();
  return x;
}

// Weighted least squares of u_t on [u_{t-1} 1] for one state, and the residual covariance;
// xs[n] = regressors(coords[n]).
void fit_state(const std::vector<RowMatrix>& coords, const std::vector<Eigen::MatrixXd>& xs,
               const std::vector<RowMatrix>& weights, int state, double scale, Eigen::MatrixXd* dynamics,
               Eigen::MatrixXd* noise_factor) {
  const long p = coords.front().cols();
  Eigen::MatrixXd xtx = Eigen::MatrixXd::Zero(p + 1, p + 1), xty = Eigen::MatrixXd::Zero(p + 1, p);
  double total = 0.0;
  for (size_t n = 0; n < coords.size(); ++n) {
    if (coords[n].rows() < 2) continue;
    const Eigen::VectorXd w = weights[n].col(state).tail(coords[n].rows() - 1);
    const Eigen::MatrixXd weighted = xs[n].array().colwise() * w.array();
    xtx.noalias() += weighted.transpose() * xs[n];
    xty.noalias() += weighted.transpose() * coords[n].bottomRows(coords[n].rows() - 1);
    total += w.sum();
  }
  // The ridge pulls A towards the identity (no motion model: stay put), not towards zero.
  Eigen::MatrixXd prior = Eigen::MatrixXd::Zero(p + 1, p);
  prior.topRows(p).setIdentity();
  const Eigen::MatrixXd ridge = kRidge * (1.0 + total) * Eigen::MatrixXd::Identity(p + 1, p + 1);
  const Eigen::MatrixXd coefficients = (xtx + ridge).ldlt().solve(xty + ridge * prior);  // (P + 1) x P
  *dynamics = coefficients.transpose();
  Eigen::MatrixXd covariance = kRidge * scale * Eigen::MatrixXd::Identity(p, p);
  for (size_t n = 0; n < coords.size(); ++n) {
    if (coords[n].rows() < 2) continue;
    const Eigen::MatrixXd r = coords[n].bottomRows(coords[n].rows() - 1) - xs[n] * coefficients;
    const Eigen::VectorXd w = weights[n].col(state).tail(coords[n].rows() - 1);
    covariance.noalias() += (r.array().colwise() * w.array()).matrix().transpose() * r;
  }
  covariance /= total + kRidge;
  *noise_factor = covariance.llt().matrixL();
}

// x = regressors(u).
RowMatrix log_evidence_of(const ArHmm& layer, const RowMatrix& u, const Eigen::MatrixXd& x) {
  const int s = layer.num_states(), p = layer.dims();
  RowMatrix out = RowMatrix::Zero(u.rows(), s);
  if (u.rows() < 2) return out;
  for (int state = 0; state < s; ++state) {
    const Eigen::MatrixXd& l = layer.noise_factor[state];
    const double log_det = l.diagonal().array().log().sum();
    // Residuals of every frame at once, whitened by the noise's Cholesky factor: L^-1 r_t.
    const Eigen::MatrixXd residual = (u.bottomRows(u.rows() - 1) - x * layer.dynamics[state].transpose()).transpose();
    const Eigen::MatrixXd white = l.triangularView<Eigen::Lower>().solve(residual);
    out.col(state).tail(u.rows() - 1) =
        (-0.5 * white.colwise().squaredNorm().array() - log_det - 0.5 * p * std::log(2 * M_PI)).transpose();
  }
  return out;
}

struct Block {
  size_t sequence;
  long begin, end;  // frames [begin, end)
};

// Per block, the mean, spread and speed of its coordinates, each column standardised over the
// blocks: what tells a stretch of walking from one of standing, whatever the gait's phase.
RowMatrix block_features(const std::vector<RowMatrix>& coords, const std::vector<Block>& blocks) {
  const long p = coords.front().cols();
  RowMatrix features(static_cast<long>(blocks.size()), 3 * p);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const RowMatrix part = coords[blocks[b].sequence].middleRows(blocks[b].begin, blocks[b].end - blocks[b].begin);
    const Eigen::RowVectorXd mean = part.colwise().mean();
    const Eigen::RowVectorXd spread = (part.rowwise() - mean).array().square().colwise().mean().sqrt();
    Eigen::RowVectorXd speed = Eigen::RowVectorXd::Zero(p);
    if (part.rows() > 1) {
      speed = (part.bottomRows(part.rows() - 1) - part.topRows(part.rows() - 1)).array().square().colwise().mean().sqrt();
    }
    features.row(static_cast<long>(b)) << mean, spread, speed;
  }
  const Eigen::RowVectorXd mean = features.colwise().mean();
  const Eigen::RowVectorXd sd = (features.rowwise() - mean).array().square().colwise().mean().sqrt().max(1e-12);
  return ((features.rowwise() - mean).array().rowwise() / sd.array()).matrix();
}

std::vector<int> cluster_blocks(const std::vector<RowMatrix>& coords, const std::vector<Block>& blocks, int clusters,
                                std::mt19937_64* rng) {
  KMeansOptions options;
  options.clusters = std::min<int>(clusters, static_cast<int>(blocks.size()));
  options.restarts = 3;
  options.seed = (*rng)();
  return kmeans(block_features(coords, blocks), options).labels;
}

// Cuts [begin, end) of a sequence into blocks of `length` frames, the first `first` long.
void cut_into_blocks(size_t sequence, long begin, long end, long first, long length, std::vector<Block>* blocks) {
  for (long stop = std::min(begin + first, end); begin < end; begin = stop, stop = std::min(stop + length, end)) {
    blocks->push_back({sequence, begin, stop});
  }
}

// A start: each sequence cut into blocks of `length` frames from a random offset, the blocks
// clustered by their features; a frame's state is its block's.
std::vector<RowMatrix> block_start(const std::vector<RowMatrix>& coords, int states, int length, std::mt19937_64* rng) {
  std::vector<Block> blocks;
  std::uniform_int_distribution<int> offset(1, length);
  for (size_t n = 0; n < coords.size(); ++n) cut_into_blocks(n, 0, coords[n].rows(), offset(*rng), length, &blocks);
  const std::vector<int> label = cluster_blocks(coords, blocks, states, rng);
  std::vector<RowMatrix> weights;
  for (const RowMatrix& u : coords) weights.push_back(RowMatrix::Constant(u.rows(), states, 0.1 / states));
  for (size_t b = 0; b < blocks.size(); ++b) {
    for (long t = blocks[b].begin; t < blocks[b].end; ++t) weights[blocks[b].sequence](t, label[b]) += 0.9;
  }
  return weights;
}

// The Dirichlet prior's pseudo-counts of each row of the transition matrix: flat (1 each, no
// transition impossible), or, for segments of `duration` frames, weighing as much as a state's
// share of the frames and alone giving runs of that mean length: n = frames / S spread as
// stay n (1 - 1 / d), leave n / d shared by the other states (the sticky HMM of Fox et al.,
// 2011, its self-transition bias kappa set by the duration rather than tuned).
Eigen::MatrixXd transition_prior(int states, long frames, double duration) {
  Eigen::MatrixXd prior = Eigen::MatrixXd::Ones(states, states);
  if (duration <= 1.0 || states < 2) return prior;
  const double n = static_cast<double>(frames) / states;
  prior.array() += n / duration / (states - 1);
  prior.diagonal().array() += n * (1.0 - 1.0 / duration) - n / duration / (states - 1);
  return prior;
}

// EM from the given state weights; returns the final log-likelihood. xs[n] = regressors(coords[n]).
double expectation_maximisation(const std::vector<RowMatrix>& coords, const std::vector<Eigen::MatrixXd>& xs,
                                int iterations, double scale, double duration, ArHmm* layer,
                                std::vector<RowMatrix>* weights) {
  const int s = static_cast<int>(weights->front().cols());
  long frames = 0;
  for (const RowMatrix& u : coords) frames += u.rows();
  const Eigen::MatrixXd prior = transition_prior(s, frames, duration);
  layer->dynamics.assign(s, Eigen::MatrixXd());
  layer->noise_factor.assign(s, Eigen::MatrixXd());
  layer->transition = Eigen::MatrixXd::Constant(s, s, 1.0 / s);
  layer->initial = Eigen::VectorXd::Constant(s, 1.0 / s);
  double log_likelihood = -std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < iterations; ++iteration) {
    for (int state = 0; state < s; ++state) {
      fit_state(coords, xs, *weights, state, scale, &layer->dynamics[state], &layer->noise_factor[state]);
    }
    Eigen::MatrixXd counts = prior;
    Eigen::VectorXd first = Eigen::VectorXd::Ones(s);
    log_likelihood = 0.0;
    const MarkovChain chain{layer->initial.array().log(), layer->transition.array().log()};
    for (size_t n = 0; n < coords.size(); ++n) {
      ChainExpectations e = forward_backward(chain, log_evidence_of(*layer, coords[n], xs[n]));
      log_likelihood += e.log_likelihood;
      counts += e.transition_counts;
      first += e.state_prob.row(0).transpose();
      (*weights)[n] = std::move(e.state_prob);
    }
    layer->transition = counts.array().colwise() / counts.rowwise().sum().array();
    layer->initial = first / first.sum();
  }
  return log_likelihood;
}

// A frame's ridge normal equations over its observed channels, summed in channel order.
Eigen::MatrixXd observed_gram(const ArHmm& layer, const RowMatrix& x, long t) {
  const long p = layer.dims();
  Eigen::MatrixXd gram = kRidge * Eigen::MatrixXd::Identity(p, p);
  for (long c = 0; c < x.cols(); ++c) {
    if (std::isfinite(x(t, c))) gram += layer.basis.col(c) * layer.basis.col(c).transpose();
  }
  return gram;
}

}  // namespace

RowMatrix principal_coordinates(const ArHmm& layer, const RowMatrix& x) {
  const long p = layer.dims(), d = x.cols();
  RowMatrix u = RowMatrix::Zero(x.rows(), p);
  // Every fully observed frame has the same normal equations: factorised once, with the sums in
  // the order a frame's own would take, so each frame's solution is the one it would get alone.
  std::optional<Eigen::LDLT<Eigen::MatrixXd>> complete;
  for (long t = 0; t < x.rows(); ++t) {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p);
    long observed = 0;
    for (long c = 0; c < d; ++c) {
      if (!std::isfinite(x(t, c))) continue;
      rhs += layer.basis.col(c) * ((x(t, c) - layer.centre(c)) / layer.scale(c));
      ++observed;
    }
    if (observed == 0) {
      if (t > 0) u.row(t) = u.row(t - 1);
      continue;
    }
    if (observed < d) {
      u.row(t) = observed_gram(layer, x, t).ldlt().solve(rhs).transpose();
      continue;
    }
    if (!complete) complete.emplace(observed_gram(layer, x, t));
    u.row(t) = complete->solve(rhs).transpose();
  }
  return u;
}

RowMatrix ar_hmm_log_evidence(const ArHmm& layer, const RowMatrix& normalised) {
  const RowMatrix u = principal_coordinates(layer, normalised);
  return log_evidence_of(layer, u, regressors(u));
}

ArHmmFit fit_ar_hmm(const std::vector<const RowMatrix*>& normalised, const ArHmmOptions& options) {
  long frames = 0;
  for (const RowMatrix* x : normalised) frames += x->rows();
  if (normalised.empty() || frames < options.states) {
    throw InputError("the state layer needs at least as many frames as states (" + std::to_string(options.states) + "), found " +
                     std::to_string(frames));
  }
  ArHmm layer;
  fit_principal_directions(normalised, options, &layer);
  std::vector<RowMatrix> coords;
  std::vector<Eigen::MatrixXd> xs;  // each sequence's regressors, the same for every EM sweep
  double variance = 0.0;
  for (const RowMatrix* x : normalised) {
    coords.push_back(principal_coordinates(layer, *x));
    xs.push_back(regressors(coords.back()));
    variance += coords.back().squaredNorm();
  }
  const double scale = std::max(variance / (static_cast<double>(frames) * layer.dims()), 1e-12);
  ArHmmFit best;
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(options.seed);
  std::vector<int> lengths = options.block_lengths;
  if (options.segment_frames > 1.0) {
    const int d = static_cast<int>(std::lround(options.segment_frames));
    lengths = {std::max(2, d / 2), std::max(2, d), std::max(2, 2 * d)};
  }
  // Every start is screened by a few EM sweeps; the most likely few go on to convergence
  // (the screened likelihoods already rank the starts the way the converged ones do). The
  // starts are drawn first, in order, from the one generator; their EM sweeps are independent
  // and run in parallel, so the fit does not depend on the thread count.
  std::vector<ArHmmFit> starts;
  for (int length : lengths) {
    // A block length that leaves fewer blocks than states cannot start every state.
    if (length > 1 && frames / length < options.states && length != lengths.front()) continue;
    for (int start = 0; start < options.starts_per_length; ++start) {
      starts.push_back({layer, block_start(coords, options.states, std::max(1, length), &rng), 0.0});
    }
  }
  auto run_em = [&](std::vector<ArHmmFit>* candidates, int iterations) {
    parallel_for(static_cast<int>(candidates->size()), options.num_threads, [&](int i) {
      ArHmmFit& candidate = (*candidates)[i];
      candidate.log_likelihood = expectation_maximisation(coords, xs, iterations, scale, options.segment_frames,
                                                          &candidate.model, &candidate.state_prob);
    });
  };
  run_em(&starts, options.screening_iterations);
  std::vector<ArHmmFit> screened;
  for (ArHmmFit& candidate : starts) {
    if (std::isfinite(candidate.log_likelihood)) screened.push_back(std::move(candidate));
  }
  std::sort(screened.begin(), screened.end(),
            [](const ArHmmFit& a, const ArHmmFit& b) { return a.log_likelihood > b.log_likelihood; });
  screened.resize(std::min<size_t>(screened.size(), static_cast<size_t>(options.starts_kept)));
  run_em(&screened, options.iterations);
  for (ArHmmFit& candidate : screened) {
    if (std::isfinite(candidate.log_likelihood) && candidate.log_likelihood > best.log_likelihood) best = candidate;
  }
  if (best.model.empty()) throw std::runtime_error("the state layer's fit found no finite likelihood");
  return best;
}

}  // namespace switchdyn
