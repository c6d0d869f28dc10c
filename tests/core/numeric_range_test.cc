// Data of extreme but finite magnitude: inside the supported range (solvers/model/value_range.h) a fit
// is the same in any units; outside it the data is rejected, naming the file, channel and frame.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "datasets/errors.h"
#include "datasets/pendulum.h"
#include "solvers/train/fit.h"
#include "solvers/infer/inference.h"
#include "solvers/model/normalization.h"
#include "solvers/model/value_range.h"

namespace switchdyn {
namespace {

Sequence short_pendulum() {
  PendulumOptions o;
  o.num_frames = 60;
  o.noise_sd = 0.01;
  Sequence s = simulate_pendulum(o);
  s.source = "pendulum.csv";
  return s;
}

Sequence in_units(Sequence s, double factor) {
  s.values *= factor;
  return s;
}

FitOptions few_rounds() {
  FitOptions o;
  o.max_rounds = 4;
  o.min_rounds = 2;
  return o;
}

struct Outcome {
  FitResult fit;
  double nrmse = 0.0;  // one-step prediction, percent
  bool finite = false;
};

Outcome fit_and_predict(const Sequence& s) {
  Outcome o{fit_model({s}, ModelConfig(), few_rounds())};
  const InferenceRun run = run_inference(o.fit.model, {s}, PredictionProtocol::kFiltered, InferOptions());
  o.nrmse = run.prediction_error.nrmse_percent();
  const Normalization& n = o.fit.model.normalization;
  const Prediction& p = run.sequences[0].prediction;
  o.finite = std::isfinite(o.nrmse) && n.offset.allFinite() && n.scale.allFinite() && (n.scale.array() > 0).all() &&
             o.fit.model.params.emission_matrix().allFinite() && p.mean.allFinite() && p.sd.allFinite();
  return o;
}

std::string message_of(const std::function<void()>& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(ChannelMoments, FiniteAndExactInHugeTinyAndOffsetUnits) {
  RowMatrix x(4, 1);
  x << 1.0, 2.0, 3.0, 4.0;  // mean 2.5, population sd sqrt(1.25)
  for (double unit : {1.0, 1e200, 1e-200, 1e-310}) {
    const RowMatrix scaled = x * unit;
    const ChannelMoments m = ChannelMoments::of({&scaled});
    EXPECT_NEAR(m.mean(0) / unit, 2.5, 1e-12) << unit;
    EXPECT_NEAR(m.sd(0) / unit, std::sqrt(1.25), 1e-6) << unit;  // 1e-310 is denormal: few bits
  }
  // A spread of 1 about 1e9: a raw sum of squares minus the squared mean cancels it to noise.
  const RowMatrix offset = (x.array() + 1e9).matrix();
  EXPECT_NEAR(ChannelMoments::of({&offset}).sd(0), std::sqrt(1.25), 1e-6);
}

TEST(ScaleEquivariance, FitsInHugeAndTinyUnitsPredictAsInOrdinaryUnits) {
  const Sequence x = short_pendulum();
  const Outcome ordinary = fit_and_predict(x);
  ASSERT_TRUE(ordinary.finite);
  // By a power of two the normalised data is the same to the bit, and so is the whole fit.
  for (double factor : {std::ldexp(1.0, 290), std::ldexp(1.0, -290)}) {
    const Outcome scaled = fit_and_predict(in_units(x, factor));
    EXPECT_TRUE(scaled.finite) << factor;
    EXPECT_EQ(scaled.nrmse, ordinary.nrmse) << factor;
  }
  // By a power of ten the normalised data differs in its last bits only.
  for (double factor : {1e90, 1e-90}) {
    const Outcome scaled = fit_and_predict(in_units(x, factor));
    EXPECT_TRUE(scaled.finite) << factor;
    EXPECT_NEAR(scaled.nrmse, ordinary.nrmse, 0.02 * ordinary.nrmse) << factor;
  }
}

TEST(ScaleEquivariance, ChannelsInHugeAndTinyUnitsTogetherFitFinitely) {
  Sequence x = short_pendulum();
  x.values.col(0) *= 1e90;
  x.values.col(1) *= 1e-90;
  for (NormalizationMode mode : {NormalizationMode::kChannelMeanGlobalScale, NormalizationMode::kChannel, NormalizationMode::kGlobal}) {
    FitOptions o = few_rounds();
    o.normalization = mode;
    const FitResult fit = fit_model({x}, ModelConfig(), o);
    EXPECT_TRUE(fit.model.normalization.scale.allFinite() && fit.model.params.emission_matrix().allFinite()) << to_string(mode);
    const InferenceRun run = run_inference(fit.model, {x}, PredictionProtocol::kFiltered, InferOptions());
    EXPECT_TRUE(std::isfinite(run.prediction_error.nrmse_percent())) << to_string(mode);
  }
}

TEST(ValueRange, ASpikeIsRejectedNamingFileChannelAndFrame) {
  Sequence x = short_pendulum();
  x.values(7, 1) = 1e200;  // the square overflows: this crashed the fit's initialisation
  const std::string message = message_of([&] { fit_model({x}, ModelConfig(), few_rounds()); });
  EXPECT_NE(message.find("pendulum.csv: channel 'y', frame 7: value 1e+200 is outside the supported range"), std::string::npos)
      << message;
}

TEST(ValueRange, AConstantChannelBeyondTheRangeIsRejected) {
  Sequence x = short_pendulum();
  x.values.col(0).setConstant(1e300);
  const std::string message = message_of([&] { fit_model({x}, ModelConfig(), few_rounds()); });
  EXPECT_NE(message.find("channel 'x', frame 0: value 1e+300"), std::string::npos) << message;
}

TEST(ValueRange, AChannelVaryingByLessThanTheMinimumSpreadIsRejected) {
  for (double unit : {1e-200, 1e-315}) {  // tiny units, and denormals
    const std::string message = message_of([&] { fit_model({in_units(short_pendulum(), unit)}, ModelConfig(), few_rounds()); });
    EXPECT_NE(message.find("pendulum.csv: channel 'x' varies by only"), std::string::npos) << unit << ": " << message;
  }
  // A constant channel, however small, is fine.
  Sequence x = short_pendulum();
  x.values.col(0).setConstant(1e-200);
  EXPECT_NO_THROW(fit_model({x}, ModelConfig(), few_rounds()));
}

TEST(ValueRange, NewDataFarOutsideTheModelsRangeIsRejected) {
  const FitResult fit = fit_model({short_pendulum()}, ModelConfig(), few_rounds());
  Sequence spike = short_pendulum();
  spike.values(5, 0) = -1e200;
  std::string message = message_of([&] { run_inference(fit.model, {spike}, PredictionProtocol::kSmoothed, InferOptions()); });
  EXPECT_NE(message.find("channel 'x', frame 5: value -1e+200 is outside the supported range"), std::string::npos) << message;
  // In range in its own units, but beyond 1e100 of the model's training spreads away: a model
  // fitted in units of 1e-50 given data in units of 1e60.
  const FitResult tiny = fit_model({in_units(short_pendulum(), 1e-50)}, ModelConfig(), few_rounds());
  message = message_of([&] { run_inference(tiny.model, {in_units(short_pendulum(), 1e60)}, PredictionProtocol::kSmoothed, InferOptions()); });
  EXPECT_NE(message.find("of the model's training spreads from its training mean"), std::string::npos) << message;
}

}  // namespace
}  // namespace switchdyn
