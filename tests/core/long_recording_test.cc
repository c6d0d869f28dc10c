// One-step prediction on a long real recording split in time: the HDM05 marker file, its first
// 70% fitted (S = 2, K = 8, the defaults otherwise, world coordinates at 30 fps), the rest
// predicted. The subject walks where the fitted part never went, so the model's own forecast
// is worse than repeating the last frame there (docs/results.md, the experiment's forecast
// block); the combined predictor (the default) must then follow the dynamics learnt online.

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/motion_file.h"
#include "solvers/train/data_splits.h"
#include "solvers/infer/inference.h"
#include "solvers/train/fit.h"

namespace switchdyn {
namespace {

const std::string kHdm = std::string(SWITCHDYN_SHARED_DATASETS) + "/c3d/HDM_bd_05-01_01_120.c3d";
const std::string kAmc = std::string(SWITCHDYN_SHARED_DATASETS) + "/cmu_amc/49_18.amc";
const std::string kAsf = std::string(SWITCHDYN_SHARED_DATASETS) + "/cmu_amc/49.asf";

TEST(LongRecording, CombinedPredictorFollowsTheDynamicsLearntOnlineWhereTheFitCannot) {
  if (!std::filesystem::exists(kHdm)) GTEST_SKIP() << "reference data not found at " << kHdm;
  const Sequence all = load_motion_file(kHdm, LoadOptions());
  ASSERT_EQ(all.num_frames(), 1480);  // 5,920 frames at 120 fps, every fourth
  const DataSplit split = holdout_split({all}, 0.3, 10);  // the experiment's `holdout 0.3`
  ASSERT_EQ(split.train.front().num_frames(), 1036);
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 8;
  FitOptions options;
  const FitResult fit = fit_model(split.train, config, options);
  InferOptions infer;
  const InferenceRun run = run_inference(fit.model, split.test, PredictionProtocol::kSmoothed, infer, Predictor::kCombined);
  const double combined = run.prediction_error.nrmse_percent();
  EXPECT_EQ(combined, run.combined_prediction_error.nrmse_percent());
  // Measured (seed 0): combined 0.495%, the adaptive forecast 0.489%, constant velocity 0.717%,
  // persistence 1.554%. The model's own corrected prediction varies with the fit's trajectory
  // (seeds 0-2 1.09, 2.65, 2.76% since the rounds' own LM solves, 1.30% for seed 0 just before),
  // so the combination is asserted below three quarters of it, not half.
  EXPECT_LT(combined, run.velocity_error.nrmse_percent());
  EXPECT_LT(combined, run.persistence_error.nrmse_percent());
  EXPECT_LT(combined, 0.75 * run.corrected_prediction_error.nrmse_percent());
  // The dynamics learnt on the recording itself beat both baselines on their own.
  EXPECT_LT(run.adaptive_prediction_error.nrmse_percent(), 0.8 * run.velocity_error.nrmse_percent());
  // Mostly the adaptive forecast's weight, a little of the fitted model's (measured corrected
  // 0.10, adaptive 0.70, persistence 0.02, constant velocity 0.18).
  const Eigen::Vector4d& weights = run.sequences.front().combined_weights;
  EXPECT_NEAR(weights.sum(), 1.0, 1e-9);
  EXPECT_GT(weights(1), weights(3));
  EXPECT_GT(weights(1), weights(0));
  EXPECT_GT(weights(0), 0.02);
  // Its sd: measured 98.4% of the entries within +-1.96 sd (z_rms 0.66: a little wide).
  EXPECT_GT(run.prediction_calibration.coverage_95(), 0.9);
  EXPECT_LT(run.prediction_calibration.coverage_95(), 0.995);
}

// CMU 49_18 (AMC, room coordinates, 30 fps): its last 30% moves as a random walk from frame to
// frame (an AR(2) of the increments fitted to those frames themselves is about 2% better than
// persistence). Dynamics learnt online from a few frames cost more than they explain there, so
// the adaptive forecast must hold itself to what the data support: its stable member.
TEST(LongRecording, AdaptiveForecastKeepsARandomWalkAtPersistence) {
  if (!std::filesystem::exists(kAmc)) GTEST_SKIP() << "reference data not found at " << kAmc;
  LoadOptions load;
  load.skeleton = kAsf;
  const Sequence all = load_motion_file(kAmc, load);
  ASSERT_EQ(all.num_frames(), 276);  // 1,102 frames at 120 fps, every fourth
  const DataSplit split = holdout_split({all}, 0.3, 10);
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 8;
  const FitResult fit = fit_model(split.train, config, FitOptions());
  const InferenceRun run = run_inference(fit.model, split.test, PredictionProtocol::kFiltered, InferOptions());
  // Measured (seed 0): adaptive 0.1277%, persistence 0.1296%, constant velocity 0.181%; the fast
  // member alone was 0.142%.
  const double adaptive = run.adaptive_prediction_error.nrmse_percent();
  EXPECT_LT(adaptive, run.persistence_error.nrmse_percent());
  EXPECT_LT(adaptive, 0.75 * run.velocity_error.nrmse_percent());
  // The default stays within 2% of persistence (measured 0.1295%).
  EXPECT_LT(run.prediction_error.nrmse_percent(), 1.02 * run.persistence_error.nrmse_percent());
}

}  // namespace
}  // namespace switchdyn
