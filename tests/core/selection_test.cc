// State matching (Hungarian assignment), data splits, the one-standard-error rule, the
// predictive density behind the held-out predictive score, the switching linear simulator,
// model selection on simulated data with a known number of states, and fit restarts.

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <numeric>
#include <random>

#include "ceres_model/transition.h"
#include "datasets/pendulum.h"
#include "datasets/switching_linear.h"
#include "datasets/switching_oscillator.h"
#include "solvers/train/data_splits.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/train/model_selection.h"
#include "solvers/infer/predict.h"
#include "solvers/train/restarts.h"
#include "solvers/evaluate/state_matching.h"

namespace switchdyn {
namespace {

// The best assignment by trying every injective map of the smaller side into the larger.
double brute_force_best(const Eigen::MatrixXd& w) {
  const bool transpose = w.rows() > w.cols();
  const Eigen::MatrixXd m = transpose ? Eigen::MatrixXd(w.transpose()) : w;
  std::vector<int> perm(m.cols());
  std::iota(perm.begin(), perm.end(), 0);
  double best = -INFINITY;
  do {
    double total = 0.0;
    for (long r = 0; r < m.rows(); ++r) total += m(r, perm[r]);
    best = std::max(best, total);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(StateMatching, HungarianEqualsBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-2.0, 5.0);
  std::uniform_int_distribution<int> size(1, 6);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::MatrixXd w(size(rng), size(rng));
    for (long r = 0; r < w.rows(); ++r) {
      for (long c = 0; c < w.cols(); ++c) w(r, c) = trial % 3 == 0 ? std::round(uniform(rng)) : uniform(rng);  // ties too
    }
    const std::vector<int> assignment = max_weight_assignment(w);
    ASSERT_EQ(assignment.size(), static_cast<size_t>(w.rows()));
    double total = 0.0;
    std::vector<int> used;
    for (long r = 0; r < w.rows(); ++r) {
      if (assignment[r] < 0) continue;
      total += w(r, assignment[r]);
      used.push_back(assignment[r]);
    }
    std::sort(used.begin(), used.end());
    EXPECT_EQ(std::adjacent_find(used.begin(), used.end()), used.end()) << "a column used twice";
    EXPECT_EQ(static_cast<long>(used.size()), std::min(w.rows(), w.cols()));
    EXPECT_NEAR(total, brute_force_best(w), 1e-9) << w;
  }
}

TEST(StateMatching, RecoversARelabellingOfNoisyPosteriors) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> pick(0, 3);
  std::uniform_real_distribution<double> noise(0.0, 0.3);
  const std::vector<int> relabel = {2, 0, 3, 1};
  RowMatrix a(200, 4), b(200, 4);
  std::vector<int> truth(200), relabelled(200);
  for (int t = 0; t < 200; ++t) {
    truth[t] = pick(rng);
    relabelled[t] = relabel[truth[t]];
    for (int s = 0; s < 4; ++s) {
      a(t, s) = (s == truth[t]) + noise(rng);
      b(t, s) = (s == relabelled[t]) + noise(rng);
    }
    a.row(t) /= a.row(t).sum();
    b.row(t) /= b.row(t).sum();
  }
  const StateMatching m = match_states({a}, {b});
  EXPECT_EQ(m.b_of_a, relabel);
  EXPECT_DOUBLE_EQ(m.agreement, 1.0);
  EXPECT_GT(m.matched_mass, 0.5);
  EXPECT_DOUBLE_EQ(matched_accuracy(relabelled, truth, 4, 4), 1.0);
  // One label against four states: the label goes to its most frequent state.
  long most = 0;
  for (int s = 0; s < 4; ++s) most = std::max<long>(most, std::count(truth.begin(), truth.end(), s));
  EXPECT_DOUBLE_EQ(matched_accuracy(truth, std::vector<int>(200, 0), 4, 1), most / 200.0);
  EXPECT_THROW(match_states({a}, {b.topRows(10)}), std::exception);
}

TEST(OneStandardErrorRule, PicksTheSmallestWithinOneSeOfTheBest) {
  // Higher is better: the best is index 2 (mean 10, SE 1); 1 (9.2) and 3 (9.5) are within one SE,
  // 0 (8.5) is not; the smallest of those within is 1.
  const std::vector<double> mean = {8.5, 9.2, 10.0, 9.5};
  const std::vector<double> se = {0.2, 0.3, 1.0, 0.1};
  const std::vector<long> size = {10, 20, 30, 40};
  OneSeChoice c = one_standard_error_rule(mean, se, size, true);
  EXPECT_EQ(c.best, 2);
  EXPECT_EQ(c.chosen, 1);
  EXPECT_DOUBLE_EQ(c.threshold, 9.0);
  // Lower is better: best is index 0 (8.5, SE 0.2); nothing else is below 8.7.
  c = one_standard_error_rule(mean, se, size, false);
  EXPECT_EQ(c.best, 0);
  EXPECT_EQ(c.chosen, 0);
  // Complexity, not position, decides; NaN scores are skipped.
  c = one_standard_error_rule({10.0, std::nan(""), 9.9}, {0.5, 0.0, 0.1}, {50, 1, 5}, true);
  EXPECT_EQ(c.best, 0);
  EXPECT_EQ(c.chosen, 2);
  EXPECT_EQ(one_standard_error_rule({std::nan("")}, {0.0}, {1}, true).chosen, -1);
}

// log of sum_s w_s N(x_obs; W_obs mu_s + b_obs, W_obs D_s W_obs^T + obs_sd^2 I), with dense covariances.
double dense_predictive_log_density(const GenerativeParams& p, const VariationalParams& q, int t, const Eigen::VectorXd& x) {
  const ModelConfig& c = p.config;
  std::vector<int> obs;
  for (int i = 0; i < x.size(); ++i) {
    if (!std::isnan(x(i))) obs.push_back(i);
  }
  const Eigen::MatrixXd w_all = p.emission_matrix();
  const Eigen::VectorXd b_all = p.emission_bias();
  std::vector<const double*> lagged;
  for (int lag : c.lags) lagged.push_back(q.mean.row(t - lag).data());
  const Eigen::VectorXd weights = predictive_state_weights(p, q, t);
  double total = 0.0;
  for (int s = 0; s < c.num_states; ++s) {
    Eigen::VectorXd mu(c.latent_dim), log_sd(c.latent_dim);
    transition_moments(p.layout(), p.transition[s].data(), lagged.data(), mu.data(), log_sd.data());
    const Eigen::MatrixXd cov_full = w_all * (2.0 * log_sd.array()).exp().matrix().asDiagonal() * w_all.transpose() +
                                     p.obs_sd * p.obs_sd * Eigen::MatrixXd::Identity(x.size(), x.size());
    const int n = static_cast<int>(obs.size());
    Eigen::MatrixXd cov(n, n);
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) {
      r(i) = x(obs[i]) - (w_all.row(obs[i]).dot(mu) + b_all(obs[i]));
      for (int j = 0; j < n; ++j) cov(i, j) = cov_full(obs[i], obs[j]);
    }
    const double log_det = std::log(cov.determinant());
    const double quad = r.dot(cov.inverse() * r);
    total += weights(s) * std::exp(-0.5 * (quad + log_det + n * std::log(2.0 * M_PI)));
  }
  return std::log(total);
}

TEST(PredictiveDensity, EqualsTheDenseGaussianMixtureAndMarginalisesMissingEntries) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (TransitionType type : {TransitionType::kLinear, TransitionType::kGated}) {
    ModelConfig c;
    c.num_states = 3;
    c.latent_dim = 2;
    c.transition = type;
    GenerativeParams p = GenerativeParams::zeros(c, 5);
    Eigen::MatrixXd w(5, 2);
    Eigen::VectorXd b(5);
    for (long i = 0; i < w.size(); ++i) w.data()[i] = normal(rng);
    for (long i = 0; i < b.size(); ++i) b(i) = normal(rng);
    p.set_emission(w, b);
    p.obs_sd = 0.3;
    for (auto& block : p.transition) {
      for (double& v : block) v = 0.4 * normal(rng);
    }
    for (auto& block : p.switch_weights) {
      for (double& v : block) v = normal(rng);
    }
    for (auto& block : p.switch_bias) {
      for (double& v : block) v = normal(rng);
    }
    VariationalParams q;
    q.mean = RowMatrix::Random(6, 2);
    q.log_sd = RowMatrix::Constant(6, 2, -1.0);
    q.state_prob = RowMatrix::Constant(6, 3, 1.0 / 3.0);
    q.state_prob.row(4) << 0.7, 0.2, 0.1;
    Eigen::VectorXd x(5);
    for (int i = 0; i < 5; ++i) x(i) = normal(rng);
    EXPECT_NEAR(predictive_log_density(p, q, 5, x.data()), dense_predictive_log_density(p, q, 5, x), 1e-9);
    x(1) = std::nan("");
    x(3) = std::nan("");
    EXPECT_NEAR(predictive_log_density(p, q, 5, x.data()), dense_predictive_log_density(p, q, 5, x), 1e-9);
    x.setConstant(std::nan(""));
    EXPECT_EQ(predictive_log_density(p, q, 5, x.data()), 0.0);
  }
}

Sequence ramp(const std::string& name, int frames) {
  Sequence s;
  s.name = name;
  s.columns = {"x"};
  s.values.resize(frames, 1);
  for (int t = 0; t < frames; ++t) s.values(t, 0) = t;
  return s;
}

TEST(DataSplits, BlocksOfOneSequenceAndFoldsOfSequences) {
  const std::vector<DataSplit> blocks = fold_splits({ramp("a", 100)}, 4, 5);
  ASSERT_EQ(blocks.size(), 4u);
  for (int f = 0; f < 4; ++f) {
    ASSERT_EQ(blocks[f].test.size(), 1u);
    EXPECT_EQ(blocks[f].test[0].num_frames(), 25);
    EXPECT_EQ(blocks[f].test[0].values(0, 0), 25.0 * f);  // block f, in order
    int train_frames = 0;
    for (const Sequence& s : blocks[f].train) train_frames += s.num_frames();
    EXPECT_EQ(train_frames, 75);
    EXPECT_EQ(blocks[f].train.size(), f == 0 || f == 3 ? 1u : 2u);  // middle blocks split the rest
  }
  std::vector<Sequence> five;
  for (int i = 0; i < 5; ++i) five.push_back(ramp("s" + std::to_string(i), 30));
  const std::vector<DataSplit> folds = fold_splits(five, 2, 5);
  EXPECT_EQ(folds[0].test.size() + folds[1].test.size(), 5u);
  EXPECT_EQ(folds[0].train.size(), folds[1].test.size());
  const DataSplit last = holdout_split({ramp("a", 100)}, 0.2, 5);
  EXPECT_EQ(last.train[0].num_frames(), 80);
  EXPECT_EQ(last.test[0].values(0, 0), 80.0);
  EXPECT_EQ(holdout_split(five, 0.2, 5).test.size(), 1u);
  EXPECT_THROW(fold_splits({ramp("a", 20)}, 5, 6), std::exception);  // blocks of 4 frames
}

TEST(ModelSelection, ParameterCountsGrowWithStatesAndLatents) {
  ModelConfig c;
  c.num_states = 1;
  const long one = count_free_parameters(c, 6);
  c.num_states = 2;
  const long two = count_free_parameters(c, 6);
  c.latent_dim = 3;
  EXPECT_LT(one, two);
  EXPECT_LT(two, count_free_parameters(c, 6));
  c.switching = SwitchType::kNonRecurrent;
  EXPECT_LT(count_free_parameters(c, 6), count_free_parameters(ModelConfig{c.num_states, 3}, 6));
}

// On data with three regimes the held-out ELBO of the paper's states (--states-from dynamics,
// whose q(s) is the ELBO's optimum) prefers switching models (S > 1), and the recommendation
// follows the rule. It does not recommend S = 3 reliably (docs/model_selection.md:
// 1 seed in 5 on the larger check), so that is not asserted.
TEST(ModelSelection, SelectionOnThreeRegimeDataFollowsTheRule) {
  SwitchingOscillatorOptions o;
  o.num_frames = 450;
  o.num_channels = 4;
  o.angular_speeds = {0.08, 0.3, 0.6};
  o.radii = {1.0, 0.5, 1.4};
  o.seed = 1;
  o.map_seed = 7;
  const Sequence data = simulate_switching_oscillator(o).sequence;
  SelectionOptions options;
  options.seeds = 1;  // as measured
  options.jobs = 2;
  options.fit.max_rounds = 60;
  options.fit.states_from = StateSource::kDynamics;
  const std::vector<ModelConfig> grid = selection_grid(ModelConfig{}, {1, 2, 3}, {2}, {{1, 2}});
  const SelectionResult r = run_selection(fold_splits({data}, 3, 6), grid, options);
  ASSERT_EQ(r.settings.size(), 3u);
  ASSERT_EQ(r.replicates.size(), 9u);
  for (const SettingSummary& s : r.settings) EXPECT_EQ(s.replicates, 3);
  const PairedChoice& c = r.choice[static_cast<int>(Criterion::kHeldoutElbo)];
  ASSERT_GE(c.chosen, 0);
  EXPECT_GT(r.settings[c.best].config.num_states, 1) << r.explanation(Criterion::kHeldoutElbo);
  EXPECT_TRUE(c.within[c.best]);
  EXPECT_TRUE(c.within[c.chosen]);
  for (size_t g = 0; g < r.settings.size(); ++g) {
    if (c.within[g]) EXPECT_LE(r.settings[c.chosen].parameters, r.settings[g].parameters);
  }
  EXPECT_NE(r.explanation(Criterion::kHeldoutElbo).find(describe_setting(r.settings[c.chosen].config)), std::string::npos);
}

TEST(SwitchingLinear, SticksToRegimesAndIsReproducible) {
  SwitchingLinearOptions o;
  o.num_frames = 2000;
  const LabelledSequence a = simulate_switching_linear(o), b = simulate_switching_linear(o);
  EXPECT_EQ(a.sequence.values, b.sequence.values);
  ASSERT_EQ(a.labels.size(), 2000u);
  int switches = 0;
  std::vector<int> count(3, 0);
  for (size_t t = 0; t < a.labels.size(); ++t) {
    ++count[a.labels[t]];
    if (t > 0 && a.labels[t] != a.labels[t - 1]) ++switches;
  }
  EXPECT_GT(switches, 20);  // about 2000 * (1 - 0.98) = 40
  EXPECT_LT(switches, 70);
  for (int c : count) EXPECT_GT(c, 300);
  o.decays.pop_back();
  EXPECT_THROW(simulate_switching_linear(o), std::exception);
}

// Selection over S (K = 2, lags {1,2}, linear transitions) on `folds` blocked folds of one
// sequence, two fits at a time.
SelectionResult select_linear_states(const Sequence& data, const std::vector<int>& states, int folds,
                                     int max_rounds = FitOptions().max_rounds) {
  ModelConfig base;
  base.transition = TransitionType::kLinear;
  SelectionOptions options;
  options.seeds = 1;  // one fit per fold, as measured (docs/model_selection.md)
  options.jobs = 2;
  options.fit.max_rounds = max_rounds;
  return run_selection(fold_splits({data}, folds, 6), selection_grid(base, states, {2}, {{1, 2}}), options);
}

// On data from the switching linear class with two regimes of distinct rotation speed, fitted
// with that class, the held-out one-step predictive log-likelihood is higher with two states than
// with one, on every fold (a second state has to be predicted before it is seen, so this is earned
// out of sample). Measured on data seeds 1-5: S = 2 ahead on all 15 folds, by 0.2-0.6 nats/frame.
TEST(ModelSelection, PredictiveScorePrefersTheSwitchOnTwoRegimeLinearData) {
  SwitchingLinearOptions o;
  o.num_frames = 400;
  o.angular_speeds = {0.1, 0.8};
  o.decays = {0.98, 0.96};
  o.stay_probability = 0.95;  // regimes of about 20 frames: both in every fold's training part
  o.seed = 3;
  o.map_seed = 7;
  const SelectionResult r = select_linear_states(simulate_switching_linear(o).sequence, {1, 2}, 3, 60);
  const int i = static_cast<int>(Criterion::kHeldoutPredictive);
  ASSERT_EQ(r.settings.size(), 2u);
  // Replicates are sorted by setting then split: S = 1 on folds 0..2, then S = 2.
  ASSERT_EQ(r.replicates.size(), 6u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_TRUE(std::isfinite(r.replicates[f].score[i]));
    EXPECT_GT(r.replicates[3 + f].score[i], r.replicates[f].score[i]) << "fold " << f;
  }
  EXPECT_GT(r.settings[1].mean[i], r.settings[0].mean[i]) << r.explanation(Criterion::kHeldoutPredictive);
  EXPECT_EQ(r.choice[i].best, 1);
}

// Three regimes of the switching linear class, 1200 frames (the docs' check, seed 4): with q(s)
// a Markov chain the fits recover the regimes and the held-out predictive score recommends
// S = 3 over S = 2 and S = 4 (docs/model_selection.md: 5 of 5 seeds; with the paper's q(s) 3,
// which recommends S = 4 on this seed, checked).
TEST(ModelSelection, PredictiveScoreRecommendsTheThreeRegimesOfLinearData) {
  SwitchingLinearOptions o;
  o.seed = 4;
  o.map_seed = 7;
  o.num_frames = 1200;
  const SelectionResult r = select_linear_states(simulate_switching_linear(o).sequence, {2, 3, 4}, 5);
  const PairedChoice& c = r.choice[static_cast<int>(Criterion::kHeldoutPredictive)];
  ASSERT_GE(c.chosen, 0);
  EXPECT_EQ(r.settings[c.chosen].config.num_states, 3) << r.explanation(Criterion::kHeldoutPredictive);
}

TEST(Restarts, KeepTheBestElboScreenAndReportAgreement) {
  PendulumOptions o;
  o.num_frames = 120;
  o.noise_sd = 0.01;
  FitOptions options;
  options.max_rounds = 30;
  RestartReport report;
  RestartOptions restarts;
  restarts.restarts = 4;
  restarts.criterion = RestartCriterion::kTrainingElbo;
  restarts.screening.round = 10;
  const FitResult best = fit_with_restarts({simulate_pendulum(o)}, ModelConfig(), options, restarts, &report);
  ASSERT_EQ(report.elbos.size(), 4u);
  EXPECT_FALSE(report.screened_out[0]);  // the first is always run to the end
  for (size_t i = 0; i < report.elbos.size(); ++i) {
    if (!report.screened_out[i]) EXPECT_GE(report.elbos[report.best], report.elbos[i]);
  }
  EXPECT_DOUBLE_EQ(best.report.final_terms.elbo(), report.elbos[report.best]);
  EXPECT_DOUBLE_EQ(report.state_agreement[report.best], 1.0);
  EXPECT_EQ(report.seeds[0], 0u);
  EXPECT_EQ(report.seeds[1], restart_seed(0, 1));
  // Restarts of neighbouring seeds never share a draw.
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) EXPECT_NE(restart_seed(1, i), restart_seed(0, j));
  }
  // A screening bar no fit can pass stops every restart after the first.
  restarts.restarts = 3;
  restarts.screening.margin = -1e9;
  fit_with_restarts({simulate_pendulum(o)}, ModelConfig(), options, restarts, &report);
  EXPECT_EQ(report.completed(), 1);
  EXPECT_EQ(report.best, 0);
}

// The default criterion keeps the restart with the lowest one-step NRMSE on the
// training data, each completed restart's score being that of its own model (recomputed here),
// and, where the ELBO would keep another restart, it keeps this one all the same.
TEST(Restarts, DefaultKeepsTheLowestTrainingPredictionError) {
  PendulumOptions o;
  o.num_frames = 120;
  o.noise_sd = 0.01;
  const std::vector<Sequence> data = {simulate_pendulum(o)};
  FitOptions options;
  options.max_rounds = 30;
  options.seed = 1;  // restarts on which the two criteria disagree (below); on 3 of seeds 1-5 they do
  RestartOptions restarts;
  restarts.restarts = 4;
  restarts.screening.round = 0;  // every restart completes
  ASSERT_EQ(restarts.criterion, RestartCriterion::kTrainingPrediction);
  RestartReport report;
  const FitResult best = fit_with_restarts(data, ModelConfig(), options, restarts, &report);
  ASSERT_EQ(report.completed(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(report.training_prediction_nrmse[report.best], report.training_prediction_nrmse[i]);
  }
  FitOptions kept = options;
  kept.seed = report.seeds[report.best];
  EXPECT_NEAR(training_prediction_nrmse(best.model, data, kept), report.training_prediction_nrmse[report.best], 1e-9);
  EXPECT_DOUBLE_EQ(best.report.final_terms.elbo(), report.elbos[report.best]);
  EXPECT_NE(report.BriefReport().find("lowest training one-step NRMSE"), std::string::npos) << report.BriefReport();
  // The ELBO criterion on the same restarts keeps the best ELBO.
  restarts.criterion = RestartCriterion::kTrainingElbo;
  RestartReport by_elbo;
  fit_with_restarts(data, ModelConfig(), options, restarts, &by_elbo);
  const int best_elbo = static_cast<int>(std::max_element(by_elbo.elbos.begin(), by_elbo.elbos.end()) - by_elbo.elbos.begin());
  EXPECT_EQ(by_elbo.best, best_elbo);
  EXPECT_EQ(by_elbo.elbos, report.elbos);  // the same fits, only the choice differs
  EXPECT_NE(by_elbo.best, report.best);     // here the two criteria disagree (measured: 2 and 1)
}

// The transition prior's purpose (docs/model_selection.md, "Why the gated S = 3 fits lose some
// held-out blocks"): on three simulated regimes with a block held out, a gated S = 3 fit finds
// the regimes on its training frames either way, but without the prior one state's network
// extrapolates badly where the held-out latent leaves that regime's training range, and the
// held-out one-step predictive score falls far below S = 2's (measured: 9.93 against 10.85
// nats/frame); with the prior the loss on this block is small (10.72), and over all folds
// select then prefers S = 3. That is of the paper's states (with the state layer's, the
// default, measured: S = 2 10.83, S = 3 10.66 with the prior and 10.43 without).
TEST(ModelSelection, TransitionPriorKeepsTheThreeStateFitOnAHeldOutBlock) {
  SwitchingLinearOptions o;
  o.seed = 0;
  o.map_seed = 7;
  o.num_frames = 1200;
  const Sequence all = simulate_switching_linear(o).sequence;
  auto frames = [&](int begin, int end, const char* name) {
    Sequence s = all;
    s.name = name;
    s.values = all.values.middleRows(begin, end - begin);
    return s;
  };
  const std::vector<Sequence> train = {frames(0, 240, "a"), frames(480, 1200, "c")};
  const std::vector<Sequence> heldout = {frames(240, 480, "b")};
  auto heldout_score = [&](int states, double prior_sd, StateSource source) {
    ModelConfig c;
    c.num_states = states;
    c.latent_dim = 2;
    FitOptions f;
    f.seed = 0;
    f.state_prior_sd = prior_sd;
    f.states_from = source;
    return score_heldout(fit_model(train, c, f).model, heldout, InferOptions()).predictive_per_frame;
  };
  const StateSource paper = StateSource::kDynamics;
  const double two = heldout_score(2, 1.0, paper), with_prior = heldout_score(3, 1.0, paper), without = heldout_score(3, 0.0, paper);
  std::printf("held-out predictive per frame: S=2 %.3f, S=3 with the prior %.3f, without %.3f\n", two, with_prior, without);
  EXPECT_GT(with_prior, without + 0.3);
  EXPECT_GT(with_prior, two - 0.25);
  EXPECT_LT(without, two - 0.5);  // the failure the prior is for (if this fails, it got better)
}

}  // namespace
}  // namespace switchdyn
