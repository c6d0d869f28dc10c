// Regression test on the authors' pendulum series with the paper's half/half split:
// S = 2, K = 2, lags {1, 2}, smoothed protocol, seeds 0-4, the paper's predictor x^ = W z^ + b. The bounds sit well above what the
// defaults reach (median ~0.7%, worst ~0.8%) and well below the authors' code (median 5.3%,
// worst 6.8%), so an accuracy regression fails here.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "datasets/csv.h"
#include "datasets/pendulum.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/infer/inference.h"
#include "solvers/train/initialize.h"

namespace switchdyn {
namespace {

const std::string kPendulum = std::string(SWITCHDYN_SHARED_DATASETS) + "/pendulum";

std::vector<double> test_nrmse_over_seeds(const std::vector<int>& lags, PredictionProtocol protocol,
                                          Predictor predictor = Predictor::kLatent) {
  const Sequence train = read_csv_sequence(kPendulum + "/train.csv");
  const Sequence test = read_csv_sequence(kPendulum + "/test.csv");
  ModelConfig config;
  config.lags = lags;
  std::vector<double> scores;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    FitOptions options;
    options.seed = seed;
    const FitResult fit = fit_model({train}, config, options);
    InferOptions infer;
    infer.seed = seed;
    scores.push_back(run_inference(fit.model, {test}, protocol, infer, predictor).prediction_error.nrmse_percent());
  }
  std::sort(scores.begin(), scores.end());
  return scores;
}

class PendulumRegression : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kPendulum + "/train.csv")) GTEST_SKIP() << "reference data not found at " << kPendulum;
  }
};

TEST_F(PendulumRegression, SmoothedOneStepNrmseOverSeeds) {
  const std::vector<double> lags12 = test_nrmse_over_seeds({1, 2}, PredictionProtocol::kSmoothed);
  const double median = lags12[2], worst = lags12[4];
  RecordProperty("median_nrmse", std::to_string(median));
  EXPECT_LE(median, 2.0) << "issue floor 5.0%; the defaults reach about 0.7%";
  EXPECT_LE(worst, 3.0) << "issue floor 7.0%";
  const std::vector<double> lag1 = test_nrmse_over_seeds({1}, PredictionProtocol::kSmoothed);
  EXPECT_GT(lag1[2], median) << "the paper's ablation: lags {1} predict worse than {1, 2}";
  // Beats persistence (20.7%) by far on every seed.
  EXPECT_LT(worst, 20.0);
}

TEST_F(PendulumRegression, ResidualCarryPredictorIsAtLeastAsAccurate) {
  const std::vector<double> latent = test_nrmse_over_seeds({1, 2}, PredictionProtocol::kSmoothed, Predictor::kLatent);
  const std::vector<double> carry = test_nrmse_over_seeds({1, 2}, PredictionProtocol::kSmoothed, Predictor::kResidualCarry);
  EXPECT_LE(carry[2], latent[2] * 1.05);
  EXPECT_LE(carry[4], 3.0);
}

// The default predictor's sd is calibrated on the test half: about 95% of the entries inside
// +-1.96 sd and standardised errors of about unit size, for both predictors. (Before
// residual-carry had its own sd it reported the latent predictor's, about 4x too wide here:
// z_rms 0.26, every entry inside.)
TEST_F(PendulumRegression, PredictiveSdIsCalibratedOnTheTestHalf) {
  const Sequence train = read_csv_sequence(kPendulum + "/train.csv");
  const Sequence test = read_csv_sequence(kPendulum + "/test.csv");
  const FitResult fit = fit_model({train}, ModelConfig(), FitOptions());
  for (Predictor predictor : {Predictor::kResidualCarry, Predictor::kLatent}) {
    const CalibrationSums c =
        run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, InferOptions(), predictor).prediction_calibration;
    EXPECT_EQ(c.count, 2 * (103 - 2));
    EXPECT_GE(c.coverage_95(), 0.85) << to_string(predictor);
    EXPECT_GE(c.z_rms(), 0.5) << to_string(predictor);
    EXPECT_LE(c.z_rms(), 1.5) << to_string(predictor);
  }
}

TEST_F(PendulumRegression, FilteredProtocolStaysClose) {
  const std::vector<double> filtered = test_nrmse_over_seeds({1, 2}, PredictionProtocol::kFiltered);
  EXPECT_LE(filtered[2], 3.0);
}

// The swing direction (the sign of the angular velocity) is the pendulum's true state. The
// full model's networks can each follow both swings, so from the default start its states
// split the frames some other way (median accuracy 0.60 over seeds 0-9, docs/results.md); after
// a linear pre-fit, which finds the two directions, the networks specialise on them instead
// (0.96). Seeds 0-4; measured medians 0.951 and 0.58.
// The paper's states (q(s) from the transition densities) follow the swing direction only
// after the linear pre-fit.
TEST_F(PendulumRegression, LinearPrefitStatesFollowTheSwingDirection) {
  const Sequence train = read_csv_sequence(kPendulum + "/train.csv");
  const Sequence test = read_csv_sequence(kPendulum + "/test.csv");
  const std::vector<int> labels = pendulum_swing_direction(test);
  std::vector<double> accuracy[2];
  for (int warmup : {0, 15}) {
    for (uint64_t seed = 0; seed < 5; ++seed) {
      FitOptions options;
      options.seed = seed;
      options.prefit = warmup > 0 ? Prefit::kLinear : Prefit::kNone;
      options.states_from = StateSource::kDynamics;
      const FitResult fit = fit_model({train}, ModelConfig(), options);
      InferOptions infer;
      infer.seed = seed;
      const InferenceRun run = run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, infer);
      accuracy[warmup > 0].push_back(matched_accuracy(most_likely_states(run.sequences[0].posterior.state_prob), labels, 2, 2));
    }
    std::sort(accuracy[warmup > 0].begin(), accuracy[warmup > 0].end());
  }
  EXPECT_GE(accuracy[1][2], 0.93) << "median with the linear pre-fit";
  EXPECT_GE(accuracy[1][0], 0.85) << "worst seed with the linear pre-fit";
  EXPECT_LT(accuracy[0][2], 0.8) << "median with no pre-fit (if this fails, it got better: update the docs)";
}

// At the defaults (the state layer) the states follow the swing direction, on every seed, and
// the prediction stays that of the pre-layer defaults (0.17-0.18%, docs/results.md).
TEST_F(PendulumRegression, DefaultStatesFollowTheSwingDirection) {
  const Sequence train = read_csv_sequence(kPendulum + "/train.csv");
  const Sequence test = read_csv_sequence(kPendulum + "/test.csv");
  const std::vector<int> labels = pendulum_swing_direction(test);
  for (uint64_t seed = 0; seed < 5; ++seed) {
    FitOptions options;
    options.seed = seed;
    const FitResult fit = fit_model({train}, ModelConfig(), options);
    InferOptions infer;
    infer.seed = seed;
    const InferenceRun run = run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, infer);
    EXPECT_GE(matched_accuracy(most_likely_states(run.sequences[0].posterior.state_prob), labels, 2, 2), 0.94) << "seed " << seed;
    EXPECT_LT(run.prediction_error.nrmse_percent(), 0.25) << "seed " << seed;
  }
}

// A round whose ELBO collapses (a step that blows a transition up while staying finite) is
// rolled back like a non-finite one, so no fit reports such a round, nor convergence after it;
// the first round after the pre-fit is compared with the pre-fit's last.
// Before the guard, the randomly initialised fit of seed 2 recorded rounds at -3.5e6 nats per
// entry and then "converged" (the wide window passed the convergence rule) at ELBO -768.
TEST_F(PendulumRegression, NoRecordedRoundCollapsesEvenFromARandomStart) {
  const Sequence train = read_csv_sequence(kPendulum + "/train.csv");
  for (uint64_t seed = 0; seed < 10; ++seed) {
    FitOptions options;
    options.seed = seed;
    options.initialization = InitializationMethod::kRandom;
    const FitResult fit = fit_model({train}, ModelConfig(), options);
    const auto& h = fit.report.history;
    for (size_t i = 1; i < h.size(); ++i) {
      EXPECT_GE(h[i].terms.elbo_per_entry(), h[i - 1].terms.elbo_per_entry() - 5.0)
          << "seed " << seed << ", round " << h[i].round;
    }
    // Nor is convergence claimed right after one: the final round is within the guard's drop of
    // the best. (A random start can still end in a poor optimum, which restarts screen out:
    // seed 2 at -0.5 nats per entry, against +3.1 to +3.6 for the others.)
    double best = -std::numeric_limits<double>::infinity();
    for (const RoundRecord& r : h) best = std::max(best, r.terms.elbo_per_entry());
    if (fit.report.converged) EXPECT_GT(fit.report.final_terms.elbo_per_entry(), best - 5.0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace switchdyn
