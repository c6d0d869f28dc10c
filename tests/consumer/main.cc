// Embeds switchdyn in another program through its installed headers and package config.
#include <cstdio>

#include <switchdyn/datasets/pendulum.h>
#include <switchdyn/solvers/train/fit.h>
#include <switchdyn/solvers/infer/inference.h>

int main() {
  switchdyn::PendulumOptions pendulum;
  pendulum.num_frames = 120;
  const switchdyn::Sequence data = switchdyn::simulate_pendulum(pendulum);
  switchdyn::FitOptions options;
  options.max_rounds = 20;
  const switchdyn::FitResult fit = switchdyn::fit_model({data}, switchdyn::ModelConfig(), options);
  const switchdyn::InferenceRun run =
      switchdyn::run_inference(fit.model, {data}, switchdyn::PredictionProtocol::kSmoothed, switchdyn::InferOptions());
  const double nrmse = run.prediction_error.nrmse_percent();
  std::printf("consumer: %s; one-step NRMSE %.3f%%\n", fit.report.BriefReport().c_str(), nrmse);
  return nrmse < 10.0 ? 0 : 1;
}
