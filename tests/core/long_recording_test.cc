// One-step prediction on a long real recording split in time: the HDM05 marker file, its first
// 70% fitted (S = 2, K = 8, the defaults otherwise, world coordinates at 30 fps), the rest
// predicted. The subject walks where the fitted part never went, so the model's own forecast
// is worse than repeating the last frame there (docs/results.md, scripts/long_recordings.sh);
// the combined predictor must then follow the better of the baselines.

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/motion_file.h"
#include "solvers/train/data_splits.h"
#include "solvers/infer/inference.h"

namespace switchdyn {
namespace {

const std::string kHdm = std::string(SWITCHDYN_SHARED_DATASETS) + "/c3d/HDM_bd_05-01_01_120.c3d";

TEST(LongRecording, CombinedPredictorFollowsTheBaselinesWhereTheModelCannot) {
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
  // Measured (seed 0): combined 0.643%, constant velocity 0.717%, persistence 1.554%. The
  // model's own corrected prediction varies with the fit's trajectory: seeds 0-2 1.58, 2.34,
  // 2.70% at be7da26, 1.09, 2.65, 2.76% since the round's own LM solves (whose rounding moved
  // seed 0's fit), so the combination is asserted below three quarters of it (0.42 and 0.59 of
  // it at seed 0), not half.
  EXPECT_LT(combined, run.velocity_error.nrmse_percent());
  EXPECT_LT(combined, run.persistence_error.nrmse_percent());
  EXPECT_LT(combined, 0.75 * run.corrected_prediction_error.nrmse_percent());
  // Mostly constant velocity's weight, some of the model's (measured 0.24 / 0.06 / 0.70).
  const Eigen::Vector3d& weights = run.sequences.front().combined_weights;
  EXPECT_NEAR(weights.sum(), 1.0, 1e-9);
  EXPECT_GT(weights(2), weights(0));
  EXPECT_GT(weights(0), 0.05);
  // Its sd: measured 97.6% of the entries within +-1.96 sd (the corrected predictor's 79%, z_rms 34).
  EXPECT_GT(run.prediction_calibration.coverage_95(), 0.9);
  EXPECT_LT(run.prediction_calibration.coverage_95(), 0.995);
}

}  // namespace
}  // namespace switchdyn
