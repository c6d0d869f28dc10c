// One-step prediction on real motion capture: CMU subject 35, trained on a walk and a run
// (35_01, 35_17), tested on two held-out trials (35_02, 35_23), the experiment's split
// (experiments/paper.cfg): S = 2, K = 5, lags {1, 2}, smoothed protocol. The corrected
// predictor must earn its place as the default here, where residual-carry's one-step errors
// are autocorrelated (docs/results.md).

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/motion_file.h"
#include "solvers/inference.h"

namespace switchdyn {
namespace {

const std::string kCmu = std::string(SWITCHDYN_SHARED_DATASETS) + "/cmu";

std::vector<Sequence> load(const std::vector<std::string>& names) {
  std::vector<Sequence> out;
  for (const std::string& name : names) out.push_back(load_motion_file(kCmu + "/" + name + ".bvh", LoadOptions()));
  return out;
}

TEST(WalkingPrediction, CorrectedPredictorBeatsResidualCarryAndTheBaselinesOnHeldOutTrials) {
  if (!std::filesystem::exists(kCmu + "/35_01.bvh")) GTEST_SKIP() << "reference data not found at " << kCmu;
  const std::vector<Sequence> train = load({"35_01", "35_17"}), test = load({"35_02", "35_23"});
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 5;
  for (uint64_t seed : {0, 1}) {
    FitOptions options;
    options.seed = seed;
    const FitResult fit = fit_model(train, config, options);
    // Measured 0.68 with seeds 0-2 (and 0.52 with root-relative positions).
    EXPECT_GT(fit.model.error_autocorrelation, 0.3) << "seed " << seed;
    EXPECT_LT(fit.model.error_autocorrelation, 0.9) << "seed " << seed;
    InferOptions infer;
    infer.seed = seed;
    const InferenceRun run = run_inference(fit.model, test, PredictionProtocol::kSmoothed, infer);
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

}  // namespace
}  // namespace switchdyn
