// One-step prediction on real motion capture: CMU subject 35, trained on a walk and a run
// (35_01, 35_17), tested on two held-out trials (35_02, 35_23), the experiment's split
// (experiments/paper.cfg): S = 2, K = 5, lags {1, 2}, smoothed protocol. The corrected
// predictor must earn its place as the default here, where residual-carry's one-step errors
// are autocorrelated (docs/results.md).

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/motion_file.h"
#include "solvers/infer/inference.h"

namespace switchdyn {
namespace {

const std::string kCmu = std::string(SWITCHDYN_SHARED_DATASETS) + "/cmu";

std::vector<Sequence> load(const std::vector<std::string>& names) {
  std::vector<Sequence> out;
  for (const std::string& name : names) out.push_back(load_motion_file(kCmu + "/" + name + ".bvh", LoadOptions()));
  return out;
}

// The paper's CMU walking settings (S = 2, K = 5, lags {1, 2}).
ModelConfig walking_config() {
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 5;
  return config;
}

TEST(WalkingPrediction, CorrectedPredictorBeatsResidualCarryAndTheBaselinesOnHeldOutTrials) {
  if (!std::filesystem::exists(kCmu + "/35_01.bvh")) GTEST_SKIP() << "reference data not found at " << kCmu;
  const std::vector<Sequence> train = load({"35_01", "35_17"}), test = load({"35_02", "35_23"});
  const ModelConfig config = walking_config();
  for (uint64_t seed : {0, 1}) {
    FitOptions options;
    options.seed = seed;
    const FitResult fit = fit_model(train, config, options);
    // Measured 0.68 with seeds 0-2 (and 0.52 with root-relative positions).
    EXPECT_GT(fit.model.error_autocorrelation, 0.3) << "seed " << seed;
    EXPECT_LT(fit.model.error_autocorrelation, 0.9) << "seed " << seed;
    InferOptions infer;
    infer.seed = seed;
    const InferenceRun run = run_inference(fit.model, test, PredictionProtocol::kSmoothed, infer, Predictor::kCorrected);
    ASSERT_EQ(run.predictor, Predictor::kCorrected);
    const double corrected = run.prediction_error.nrmse_percent();
    EXPECT_EQ(corrected, run.corrected_prediction_error.nrmse_percent());
    // Measured 0.80-0.82% against residual-carry's 1.12-1.15% (seeds 0-2).
    EXPECT_LT(corrected, 0.9 * run.carry_prediction_error.nrmse_percent()) << "seed " << seed;
    EXPECT_LT(corrected, run.velocity_error.nrmse_percent()) << "constant velocity, 2.78%";
    EXPECT_LT(corrected, run.persistence_error.nrmse_percent()) << "persistence, 4.69%";
    // Its sd stays calibrated to within a few points (measured 96.8% within +-1.96 sd, seed 0).
    EXPECT_GT(run.prediction_calibration.coverage_95(), 0.85) << "seed " << seed;
    EXPECT_LT(run.prediction_calibration.coverage_95(), 0.995) << "seed " << seed;
  }
}

// Inference with the model fixed can take a posterior step that sends the ELBO from +1.2 to
// -3237 nats per entry, and then "converge" there: this fit and inference seed did (ELBO -354
// nats per frame, test NRMSE 0.90%, against -78 and 0.70% for 14 other inference seeds of the
// same model). Such a round is rolled back and redrawn, as in training.
TEST(WalkingPrediction, InferenceRollsBackARoundWhoseElboCollapses) {
  if (!std::filesystem::exists(kCmu + "/35_01.bvh")) GTEST_SKIP() << "reference data not found at " << kCmu;
  const std::vector<Sequence> train = load({"35_01", "35_17"}), test = load({"35_02", "35_23"});
  ModelConfig config = walking_config();
  FitOptions options;
  options.seed = 3000013;  // restart 3 of seed 4 (restart_seed), with the paper's states
  options.states_from = StateSource::kDynamics;
  const FitResult fit = fit_model(train, config, options);
  InferOptions infer;
  infer.seed = options.seed;
  const InferenceRun run = run_inference(fit.model, test, PredictionProtocol::kSmoothed, infer);
  EXPECT_GT(elbo_per_frame(run), -150.0);  // measured -78.3 with the rollback, -353.7 without
  EXPECT_LT(run.prediction_error.nrmse_percent(), 0.8);  // 0.70 and 0.90%
  // Here (S = 1, seed 8) every retry from the same trust regions collapsed again, five times
  // (the inference then stops at its last good round, 4); the retries' smaller trust regions
  // let it go on to convergence.
  config.num_states = 1;
  options.seed = 8;
  infer.seed = 8;
  const FitResult one_state = fit_model(train, config, options);
  FitReport report;
  infer_posteriors(one_state.model, normalise_for_model(one_state.model, test), infer, &report);
  EXPECT_TRUE(report.converged) << report.stop_reason;
  EXPECT_GT(report.rounds, 4);
}

// Inference on motion the training part does not contain (CMU golf: fitted to the backswing and
// downswing, inferred on the follow-through, the experiment's split) starts at -325 nats per
// entry, and its per-round ELBO estimate then moves by up to a third of that: not a collapse.
// (A fixed 5-nats-per-entry rule rolled back every round there and failed the inference.)
TEST(WalkingPrediction, InferenceFarOutsideTheTrainingRangeIsNotTakenForACollapse) {
  if (!std::filesystem::exists(kCmu + "/64_29.bvh")) GTEST_SKIP() << "reference data not found at " << kCmu;
  const Sequence swing = load({"64_29"}).front();
  const int test_frames = static_cast<int>(swing.num_frames() * 0.3);
  Sequence train = swing, test = swing;
  train.values = swing.values.topRows(swing.num_frames() - test_frames);
  test.values = swing.values.bottomRows(test_frames);
  ModelConfig config;
  config.num_states = 4;
  config.latent_dim = 10;
  FitOptions options;
  options.seed = 0;
  const FitResult fit = fit_model({train}, config, options);
  InferOptions infer;
  infer.seed = 0;
  const InferenceRun run = run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, infer);
  // Measured 0.75% (persistence 0.89%).
  EXPECT_LT(run.prediction_error.nrmse_percent(), run.persistence_error.nrmse_percent());
}

}  // namespace
}  // namespace switchdyn
