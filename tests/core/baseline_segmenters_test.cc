// The baseline segmenters against data whose regimes are known: blobs for k-means, a
// two-regime Gaussian chain for the Gaussian HMM, switching rotations for the sticky AR-HMM;
// then missing entries, dead channels and degenerate input.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "datasets/errors.h"
#include "datasets/switching_linear.h"
#include "datasets/switching_oscillator.h"
#include "solvers/evaluate/baseline_segmenters.h"
#include "solvers/variational/hmm_chain.h"

namespace switchdyn {
namespace {

std::vector<int> concatenated(const StatePaths& paths) {
  std::vector<int> all;
  for (const auto& p : paths) all.insert(all.end(), p.begin(), p.end());
  return all;
}

// Share of frames whose state, renamed by the best of all renamings, is the true label.
double matched_accuracy(const std::vector<int>& truth, const std::vector<int>& found, int states) {
  EXPECT_EQ(truth.size(), found.size());
  std::vector<int> rename(states);
  std::iota(rename.begin(), rename.end(), 0);
  double best = 0.0;
  do {
    long hits = 0;
    for (size_t t = 0; t < truth.size(); ++t) hits += rename[found[t]] == truth[t];
    best = std::max(best, static_cast<double>(hits) / truth.size());
  } while (std::next_permutation(rename.begin(), rename.end()));
  return best;
}

int switches(const StatePaths& paths) {
  int n = 0;
  for (const auto& p : paths) {
    for (size_t t = 1; t < p.size(); ++t) n += p[t] != p[t - 1];
  }
  return n;
}

void expect_valid(const StatePaths& paths, const std::vector<const RowMatrix*>& data, int states) {
  ASSERT_EQ(paths.size(), data.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    ASSERT_EQ(static_cast<long>(paths[i].size()), data[i]->rows());
    for (int s : paths[i]) {
      EXPECT_GE(s, 0);
      EXPECT_LT(s, states);
    }
  }
}

// forward_backward and viterbi_path against the sum and the maximum over all 3^5 state paths of
// a small chain, with evidence far apart in scale (the scaling must not lose it).
TEST(HmmChain, MatchesEnumerationOfAllPaths) {
  const int states = 3, frames = 5;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> uniform(0.1, 1.0);
  MarkovChain chain;
  Eigen::MatrixXd p(states, states);
  for (int i = 0; i < p.size(); ++i) p.data()[i] = uniform(rng);
  const Eigen::Vector3d initial(0.2, 0.5, 0.3);
  chain.log_initial = initial.array().log();
  chain.log_transition = (p.array().colwise() / p.rowwise().sum().array()).log();
  RowMatrix log_evidence(frames, states);
  for (int i = 0; i < log_evidence.size(); ++i) log_evidence.data()[i] = -300.0 * (i % 4) + 5.0 * uniform(rng);
  double total = 0.0, best = -1e300;
  RowMatrix marginal = RowMatrix::Zero(frames, states);
  Eigen::MatrixXd pairs = Eigen::MatrixXd::Zero(states, states);
  std::vector<int> path(frames, 0), best_path;
  const double offset = log_evidence.rowwise().maxCoeff().sum();  // keeps exp() in range
  for (int code = 0; code < 243; ++code) {
    for (int t = 0, c = code; t < frames; ++t, c /= states) path[t] = c % states;
    double log_p = chain.log_initial(path[0]) + log_evidence(0, path[0]);
    for (int t = 1; t < frames; ++t) log_p += chain.log_transition(path[t - 1], path[t]) + log_evidence(t, path[t]);
    const double weight = std::exp(log_p - offset);
    total += weight;
    for (int t = 0; t < frames; ++t) marginal(t, path[t]) += weight;
    for (int t = 1; t < frames; ++t) pairs(path[t - 1], path[t]) += weight;
    if (log_p > best) {
      best = log_p;
      best_path = path;
    }
  }
  const ChainExpectations e = forward_backward(chain, log_evidence);
  EXPECT_NEAR(e.log_likelihood, std::log(total) + offset, 1e-9);
  EXPECT_LT((e.state_prob - marginal / total).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((e.transition_counts - pairs / total).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(viterbi_path(chain, log_evidence), best_path);
}

// Two sequences of three well-separated blobs in 4 channels, blob sizes unequal.
struct Blobs {
  std::vector<RowMatrix> data;
  std::vector<int> labels;
};

Blobs three_blobs() {
  const RowMatrix centres = (RowMatrix(3, 4) << 0, 0, 0, 0, 8, -8, 0, 4, -6, 6, 9, 0).finished();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Blobs b;
  for (int sequence = 0; sequence < 2; ++sequence) {
    RowMatrix x(150, 4);
    for (long t = 0; t < x.rows(); ++t) {
      const int blob = (t * 7 + sequence) % 10 < 5 ? 0 : ((t % 3 == 0) ? 1 : 2);
      for (int c = 0; c < 4; ++c) x(t, c) = centres(blob, c) + normal(rng);
      b.labels.push_back(blob);
    }
    x.col(3) *= 100.0;  // standardisation must undo a channel's units
    b.data.push_back(x);
  }
  return b;
}

std::vector<const RowMatrix*> pointers(const std::vector<RowMatrix>& data) {
  std::vector<const RowMatrix*> out;
  for (const RowMatrix& d : data) out.push_back(&d);
  return out;
}

TEST(KMeansFrames, RecoversSeparatedBlobsExactlyAndIsDeterministic) {
  const Blobs blobs = three_blobs();
  BaselineOptions o;
  o.num_states = 3;
  o.seed = 11;
  const StatePaths first = kmeans_frames(pointers(blobs.data), o);
  expect_valid(first, pointers(blobs.data), 3);
  EXPECT_EQ(matched_accuracy(blobs.labels, concatenated(first), 3), 1.0);
  EXPECT_EQ(kmeans_frames(pointers(blobs.data), o), first);
  o.seed = 12;
  EXPECT_EQ(matched_accuracy(blobs.labels, concatenated(kmeans_frames(pointers(blobs.data), o)), 3), 1.0);
}

// A 2-state Markov chain (stay 0.97) emitting in 3 channels: state 0 N(0, I), state 1 a shifted
// mean and a thin, correlated covariance, so means alone leave the regimes overlapping.
LabelledSequence gaussian_regimes(int frames, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d mean1(1.5, 1.0, 0.0);
  Eigen::Matrix3d cov1;
  cov1 << 0.3, 0.25, 0.0, 0.25, 0.3, 0.0, 0.0, 0.0, 0.05;
  const Eigen::Matrix3d root1 = cov1.llt().matrixL();
  LabelledSequence out;
  out.sequence.values.resize(frames, 3);
  int state = 0;
  for (int t = 0; t < frames; ++t) {
    if (t > 0 && uniform(rng) > 0.97) state = 1 - state;
    const Eigen::Vector3d e(normal(rng), normal(rng), normal(rng));
    out.sequence.values.row(t) = (state == 0 ? e : Eigen::Vector3d(mean1 + root1 * e)).transpose();
    out.labels.push_back(state);
  }
  return out;
}

TEST(GaussianHmm, RecoversRegimesDifferingInMeanAndCovariance) {
  const LabelledSequence sim = gaussian_regimes(2000, 5);
  BaselineOptions o;
  o.num_states = 2;
  o.principal_components = 3;
  const std::vector<const RowMatrix*> data = {&sim.sequence.values};
  const StatePaths paths = gaussian_hmm(data, o);
  expect_valid(paths, data, 2);
  const double accuracy = matched_accuracy(sim.labels, paths[0], 2);
  std::printf("gaussian hmm accuracy %.4f (k-means %.4f)\n", accuracy,
              matched_accuracy(sim.labels, kmeans_frames(data, o)[0], 2));
  EXPECT_GE(accuracy, 0.95);
  EXPECT_EQ(gaussian_hmm(data, o), paths);
}

// Two rotations of the same radius, 0.15 and 0.45 rad per frame, runs of 40-60 frames, seen
// through a random linear map in 6 channels: only the dynamics tell the regimes apart.
LabelledSequence switching_rotations(double noise_sd, uint64_t seed) {
  SwitchingOscillatorOptions o;
  o.num_frames = 1500;
  o.angular_speeds = {0.15, 0.45};
  o.radii = {1.0, 1.0};
  o.min_duration = 40;
  o.max_duration = 60;
  o.noise_sd = noise_sd;
  o.seed = seed;
  o.map_seed = 2;
  return simulate_switching_oscillator(o);
}

BaselineOptions two_state_ar() {
  BaselineOptions o;
  o.num_states = 2;
  o.expected_duration = 50.0;
  return o;
}

TEST(StickyArHmm, RecoversSwitchingRotations) {
  const LabelledSequence sim = switching_rotations(0.02, 1);
  const std::vector<const RowMatrix*> data = {&sim.sequence.values};
  const StatePaths paths = sticky_ar_hmm(data, two_state_ar());
  expect_valid(paths, data, 2);
  const double accuracy = matched_accuracy(sim.labels, paths[0], 2);
  std::printf("sticky ar-hmm accuracy %.4f, %d switches (truth %d)\n", accuracy, switches(paths),
              switches({sim.labels}));
  EXPECT_GE(accuracy, 0.95);
  EXPECT_EQ(sticky_ar_hmm(data, two_state_ar()), paths);
}

// The switching linear model's spirals (overlapping in space) under heavy noise (0.2 per channel):
// without the sticky prior EM settles on states that flicker frame by frame (measured: 1686
// switches, accuracy 0.51); with it the runs hold together (24 switches, 0.63; truth 41). On
// cleaner data the two agree: the counts then carry the stickiness themselves.
TEST(StickyArHmm, StickinessSuppressesSpuriousSwitches) {
  SwitchingLinearOptions s;
  s.num_frames = 2000;
  s.angular_speeds = {0.1, 0.3};
  s.decays = {0.98, 0.98};
  s.noise_sd = 0.2;
  s.seed = 4;
  const LabelledSequence sim = simulate_switching_linear(s);
  const std::vector<const RowMatrix*> data = {&sim.sequence.values};
  BaselineOptions sticky = two_state_ar(), plain = two_state_ar();
  plain.expected_duration = 0.0;
  const StatePaths with = sticky_ar_hmm(data, sticky), without = sticky_ar_hmm(data, plain);
  std::printf("switches: truth %d, sticky %d (accuracy %.4f), not sticky %d (accuracy %.4f)\n", switches({sim.labels}),
              switches(with), matched_accuracy(sim.labels, with[0], 2), switches(without),
              matched_accuracy(sim.labels, without[0], 2));
  EXPECT_LT(10 * switches(with), switches(without));
  EXPECT_LT(switches(with), 2 * switches({sim.labels}));
  EXPECT_GE(matched_accuracy(sim.labels, with[0], 2), matched_accuracy(sim.labels, without[0], 2));
}

// Every tenth entry (at random) missing.
RowMatrix with_missing(RowMatrix x, double share, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (long i = 0; i < x.size(); ++i) {
    if (uniform(rng) < share) x.data()[i] = std::nan("");
  }
  return x;
}

TEST(BaselineSegmenters, MissingEntriesAndDeadChannels) {
  const LabelledSequence sim = switching_rotations(0.02, 7);
  RowMatrix x(sim.sequence.values.rows(), sim.sequence.values.cols() + 2);
  x << with_missing(sim.sequence.values, 0.1, 8), Eigen::VectorXd::Constant(x.rows(), 3.0),
      Eigen::VectorXd::Constant(x.rows(), std::nan(""));
  const std::vector<const RowMatrix*> data = {&x};
  const StatePaths ar = sticky_ar_hmm(data, two_state_ar());
  expect_valid(ar, data, 2);
  const double accuracy = matched_accuracy(sim.labels, ar[0], 2);
  std::printf("sticky ar-hmm with 10%% missing, a constant and an empty channel: accuracy %.4f\n", accuracy);
  EXPECT_GE(accuracy, 0.9);
  expect_valid(gaussian_hmm(data, two_state_ar()), data, 2);
  expect_valid(kmeans_frames(data, two_state_ar()), data, 2);
}

TEST(BaselineSegmenters, ShortSequencesAndNothingToSegment) {
  const LabelledSequence sim = switching_rotations(0.02, 9);
  const RowMatrix one = sim.sequence.values.topRows(1), none = sim.sequence.values.topRows(0);
  const std::vector<const RowMatrix*> data = {&sim.sequence.values, &one, &none};
  BaselineOptions o = two_state_ar();
  o.num_states = 3;
  expect_valid(kmeans_frames(data, o), data, 3);
  expect_valid(gaussian_hmm(data, o), data, 3);
  expect_valid(sticky_ar_hmm(data, o), data, 3);
  // More states than frames, and a sequence that never varies.
  const RowMatrix flat = RowMatrix::Constant(4, 3, 1.0);
  o.num_states = 6;
  for (const auto& paths : {kmeans_frames({&flat}, o), gaussian_hmm({&flat}, o), sticky_ar_hmm({&flat}, o)}) {
    expect_valid(paths, {&flat}, 6);
  }
}

TEST(BaselineSegmenters, RejectsNoStatesAndNoFrames) {
  const LabelledSequence sim = switching_rotations(0.02, 9);
  const RowMatrix none = sim.sequence.values.topRows(0);
  BaselineOptions o;
  o.num_states = 0;
  EXPECT_THROW(kmeans_frames({&sim.sequence.values}, o), InputError);
  EXPECT_THROW(gaussian_hmm({&sim.sequence.values}, o), InputError);
  EXPECT_THROW(sticky_ar_hmm({&sim.sequence.values}, o), InputError);
  o.num_states = 2;
  EXPECT_THROW(sticky_ar_hmm({&none}, o), InputError);
  EXPECT_THROW(gaussian_hmm({}, o), InputError);
  o.expected_duration = 0.5;
  EXPECT_THROW(sticky_ar_hmm({&sim.sequence.values}, o), InputError);
}

}  // namespace
}  // namespace switchdyn
