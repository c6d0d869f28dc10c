// The state layer (solvers/train/ar_hmm.h): its fit, its evidence, and its place in the model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "datasets/errors.h"
#include "datasets/pendulum.h"
#include "datasets/switching_linear.h"
#include "solvers/train/ar_hmm.h"
#include "solvers/train/fit.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/model/model_io.h"
#include "solvers/infer/segment.h"

namespace switchdyn {
namespace {

// Its fit to switching-linear data of a seed, three states.
ArHmm layer_of(const LabelledSequence& data) {
  ArHmmOptions options;
  options.states = 3;
  return fit_ar_hmm({&data.sequence.values}, options).model;
}

LabelledSequence switching_linear(uint64_t seed) {
  SwitchingLinearOptions o;
  o.seed = seed;
  o.map_seed = seed;
  return simulate_switching_linear(o);
}

TEST(StateLayer, RecoversTheRegimesOfSwitchingLinearData) {
  for (uint64_t seed : {0, 1, 2}) {
    const LabelledSequence data = switching_linear(seed);
    ArHmmOptions options;
    options.states = 3;
    options.seed = seed;
    const ArHmmFit fit = fit_ar_hmm({&data.sequence.values}, options);
    EXPECT_GE(matched_accuracy(most_likely_states(fit.state_prob[0]), data.labels, 3, 3), 0.95) << "seed " << seed;
    for (const Eigen::MatrixXd& l : fit.model.noise_factor) EXPECT_TRUE((l.diagonal().array() > 0).all());
    EXPECT_NEAR(fit.model.transition.rowwise().sum().maxCoeff(), 1.0, 1e-12);
  }
}

int switches(const std::vector<int>& path) {
  int n = 0;
  for (size_t t = 1; t < path.size(); ++t) n += path[t] != path[t - 1];
  return n;
}

// A segment duration (fit --segment-duration) makes the states stickier: on noisy data whose
// regimes last about 100 frames, far fewer switches than the data alone give, and no worse
// accuracy.
TEST(StateLayer, ASegmentDurationMakesTheStatesStickier) {
  SwitchingLinearOptions o;
  o.seed = 8;
  o.map_seed = 8;
  o.stay_probability = 0.99;
  o.process_sd = 0.2;
  o.noise_sd = 0.6;
  const LabelledSequence data = simulate_switching_linear(o);
  ArHmmOptions options;
  options.states = 3;
  const ArHmmFit free = fit_ar_hmm({&data.sequence.values}, options);
  options.segment_frames = 100;
  const ArHmmFit sticky = fit_ar_hmm({&data.sequence.values}, options);
  const std::vector<int> a = most_likely_states(free.state_prob[0]), b = most_likely_states(sticky.state_prob[0]);
  std::printf("switches: truth %d, free %d, sticky %d; accuracy free %.3f, sticky %.3f\n", switches(data.labels), switches(a),
              switches(b), matched_accuracy(a, data.labels, 3, 3), matched_accuracy(b, data.labels, 3, 3));
  EXPECT_LT(switches(b), switches(a) / 2);
  EXPECT_LE(switches(b), 3 * switches(data.labels));
  EXPECT_GE(matched_accuracy(b, data.labels, 3, 3), matched_accuracy(a, data.labels, 3, 3) - 0.02);
  EXPECT_GT(sticky.model.transition.diagonal().minCoeff(), free.model.transition.diagonal().minCoeff());
}

TEST(StateLayer, IsDeterministicForASeed) {
  const LabelledSequence data = switching_linear(4);
  ArHmmOptions options;
  options.states = 3;
  options.seed = 11;
  const ArHmmFit a = fit_ar_hmm({&data.sequence.values}, options), b = fit_ar_hmm({&data.sequence.values}, options);
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  EXPECT_EQ(a.state_prob[0], b.state_prob[0]);
}

// The starts' EM sweeps run in parallel; which thread runs which start changes nothing.
TEST(StateLayer, IsTheSameOnAnyNumberOfThreads) {
  const LabelledSequence data = switching_linear(4);
  ArHmmOptions options;
  options.states = 3;
  options.seed = 11;
  const ArHmmFit one = fit_ar_hmm({&data.sequence.values}, options);
  for (int threads : {2, 3}) {
    options.num_threads = threads;
    const ArHmmFit many = fit_ar_hmm({&data.sequence.values}, options);
    EXPECT_EQ(one.log_likelihood, many.log_likelihood) << threads << " threads";
    EXPECT_EQ(one.state_prob[0], many.state_prob[0]) << threads << " threads";
    EXPECT_EQ(one.model.transition, many.model.transition) << threads << " threads";
  }
}

// Row t of the evidence reads frames t - 1 and t only: the filtered protocol may use it.
TEST(StateLayer, EvidenceIsCausal) {
  const LabelledSequence data = switching_linear(5);
  const ArHmm layer = layer_of(data);
  RowMatrix changed = data.sequence.values;
  changed.row(300).array() += 1.0;
  const RowMatrix before = ar_hmm_log_evidence(layer, data.sequence.values), after = ar_hmm_log_evidence(layer, changed);
  EXPECT_EQ(before.topRows(300), after.topRows(300));
  EXPECT_NE(before.row(300), after.row(300));
  EXPECT_NE(before.row(301), after.row(301));
  EXPECT_EQ(before.bottomRows(before.rows() - 302), after.bottomRows(after.rows() - 302));
  EXPECT_TRUE(before.row(0).isZero());
}

// Data of rank 2 in 6 channels: a frame with one channel missing projects where the full frame does.
TEST(StateLayer, PrincipalCoordinatesFitTheObservedEntries) {
  const LabelledSequence data = switching_linear(6);
  const ArHmm layer = layer_of(data);
  RowMatrix gappy = data.sequence.values;
  gappy(100, 2) = std::nan("");
  for (long c = 0; c < gappy.cols(); ++c) gappy(200, c) = std::nan("");
  const RowMatrix full = principal_coordinates(layer, data.sequence.values), part = principal_coordinates(layer, gappy);
  EXPECT_LT((full.row(100) - part.row(100)).norm(), 0.1 * full.row(100).norm() + 0.05);
  EXPECT_EQ(part.row(200), part.row(199));  // nothing observed: the previous frame's
}

TEST(StateLayer, RejectsFewerFramesThanStates) {
  const RowMatrix two = RowMatrix::Random(2, 3);
  ArHmmOptions options;
  options.states = 3;
  EXPECT_THROW(fit_ar_hmm({&two}, options), InputError);
}

Sequence pendulum(int frames) {
  PendulumOptions o;
  o.num_frames = frames;
  o.noise_sd = 0.01;
  return simulate_pendulum(o);
}

FitOptions quick_fit() {
  FitOptions o;
  o.max_rounds = 10;
  o.min_rounds = 3;
  return o;
}

// The model file keeps the layer: a loaded model infers the same states as the fitted one.
TEST(StateLayer, SurvivesTheModelFile) {
  const Sequence s = pendulum(120);
  const FitResult fit = fit_model({s}, ModelConfig(), quick_fit());
  ASSERT_FALSE(fit.model.state_layer.empty());
  const Model loaded = deserialize_model(serialize_model(fit.model), "m.sdm");
  ASSERT_EQ(loaded.state_layer.num_states(), fit.model.state_layer.num_states());
  const RowMatrix x = normalise_for_model(fit.model, {s}).front();
  EXPECT_LT((ar_hmm_log_evidence(loaded.state_layer, x) - ar_hmm_log_evidence(fit.model.state_layer, x)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(serialize_model(loaded), serialize_model(fit.model));
  // A layer block left out is named.
  std::string text = serialize_model(fit.model);
  const size_t at = text.find("state_layer_noise 1 ");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) - at + 1);
  try {
    deserialize_model(text, "m.sdm");
    FAIL() << "a model without a layer block was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.sdm"), std::string::npos) << e.what();
  }
}

TEST(StateLayer, OnlyWhenStatesComeFromTheDataAndThereAreSeveral) {
  const Sequence s = pendulum(80);
  FitOptions paper = quick_fit();
  paper.states_from = StateSource::kDynamics;
  EXPECT_TRUE(fit_model({s}, ModelConfig(), paper).model.state_layer.empty());
  ModelConfig one;
  one.num_states = 1;
  EXPECT_TRUE(fit_model({s}, one, quick_fit()).model.state_layer.empty());
  // With the layer every training frame's q(s) weighs its evidence, fixed by the data.
  const FitResult fit = fit_model({s}, ModelConfig(), quick_fit());
  EXPECT_EQ(fit.posteriors[0].state_evidence.rows(), s.num_frames());
  EXPECT_EQ(fit.posteriors[0].state_evidence.cols(), 2);
}

}  // namespace
}  // namespace switchdyn
