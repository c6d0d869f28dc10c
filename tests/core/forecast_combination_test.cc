// The online combination of one-step forecasts (solvers/infer/forecast_combination.h).

#include <gtest/gtest.h>

#include <cmath>

#include "solvers/infer/forecast_combination.h"

namespace switchdyn {
namespace {

RowMatrix sine(int frames, int channels, double phase = 0.0) {
  RowMatrix x(frames, channels);
  for (int t = 0; t < frames; ++t) {
    for (int c = 0; c < channels; ++c) x(t, c) = std::sin(0.2 * t + c + phase);
  }
  return x;
}

// Errors of +1 and +2 on every entry: mean squared errors 1 and 4, so weights 1 : 4^-p from the
// second predicted frame on (4/5 and 1/5 for Bates-Granger's p = 1, 16/17 and 1/17 for the
// default p = 2; the first forecaster's alone on the first frame, before any error), and the
// mixture sd.
TEST(ForecastCombination, WeightsAreTheDiscountedErrorsToTheMinusExponent) {
  const RowMatrix data = sine(20, 3);
  const RowMatrix a = data.array() + 1.0, b = data.array() + 2.0;
  const RowMatrix sd = RowMatrix::Constant(20, 3, 0.5);
  for (double exponent : {1.0, 2.0}) {
    SCOPED_TRACE(exponent);
    CombinationOptions options;
    options.exponent = exponent;
    const CombinedForecast out = combine_forecasts(data, {&a, &b}, {&sd, nullptr}, 2, options);
    EXPECT_DOUBLE_EQ(out.weights(2, 0), 1.0);
    EXPECT_NEAR(out.mean(2, 1), data(2, 1) + 1.0, 1e-12);
    EXPECT_NEAR(out.sd(2, 1), 0.5, 1e-12);
    const double w = 1.0 / (1.0 + std::pow(4.0, -exponent)), shift = w * 1.0 + (1 - w) * 2.0;
    for (int t = 3; t < 20; ++t) {
      EXPECT_NEAR(out.weights(t, 0), w, 1e-12) << t;
      EXPECT_NEAR(out.mean(t, 2), data(t, 2) + shift, 1e-12) << t;
      // b's sd is its own rms error, 2; the mixture's: w (0.5^2 + (1 - shift)^2) + (1 - w) (2^2 + (2 - shift)^2).
      EXPECT_NEAR(out.sd(t, 0), std::sqrt(w * (0.25 + (1 - shift) * (1 - shift)) + (1 - w) * (4.0 + (2 - shift) * (2 - shift))),
                  1e-12)
          << t;
    }
    EXPECT_EQ(out.weights.row(1).sum(), 0.0);  // before first_row: the first forecaster's
    EXPECT_EQ(out.mean.row(1), a.row(1));
    EXPECT_NEAR(out.mean_weights()(0), (1.0 + 17 * w) / 18, 1e-12);
  }
}

// A forecaster that is exact takes all the weight once it has been seen to be.
TEST(ForecastCombination, AnExactForecasterTakesAllTheWeight) {
  const RowMatrix data = sine(30, 2), noisy = sine(30, 2, 0.3);
  const RowMatrix sd = RowMatrix::Constant(30, 2, 0.1);
  const CombinedForecast out = combine_forecasts(data, {&noisy, &data}, {&sd, nullptr}, 2);
  for (int t = 3; t < 30; ++t) EXPECT_EQ(out.mean.row(t), data.row(t)) << t;
}

// Causal: frame t's combination does not depend on frames t, t+1, ... of the data.
TEST(ForecastCombination, UsesNothingFromTheFrameItPredictsOn) {
  RowMatrix data = sine(40, 3);
  const RowMatrix a = sine(40, 3, 0.1), b = sine(40, 3, -0.25), c = sine(40, 3, 0.4);
  const RowMatrix sd = RowMatrix::Constant(40, 3, 0.2);
  const CombinedForecast before = combine_forecasts(data, {&a, &b, &c}, {&sd, nullptr, nullptr}, 2);
  data.bottomRows(20).array() += 5.0;  // rows 20.. change
  const CombinedForecast after = combine_forecasts(data, {&a, &b, &c}, {&sd, nullptr, nullptr}, 2);
  EXPECT_EQ(before.mean.topRows(21), after.mean.topRows(21));
  EXPECT_EQ(before.sd.topRows(21), after.sd.topRows(21));
  EXPECT_NE(before.mean.row(21), after.mean.row(21));
}

// An entry one forecaster leaves NaN comes from the others; a missing data entry adds no error.
TEST(ForecastCombination, MissingForecastsAndDataAreLeftOut) {
  RowMatrix data = sine(10, 2);
  RowMatrix a = data.array() + 1.0, b = data.array() + 3.0;
  b(5, 1) = std::nan("");
  data(4, 0) = std::nan("");
  const RowMatrix sd = RowMatrix::Constant(10, 2, 1.0);
  const CombinedForecast out = combine_forecasts(data, {&a, &b}, {&sd, nullptr}, 2);
  EXPECT_NEAR(out.mean(5, 1), a(5, 1), 1e-12);
  EXPECT_NEAR(out.weights(5, 0), 81.0 / 82.0, 1e-12);  // errors 1 and 9, squared
  EXPECT_TRUE(std::isfinite(out.mean(5, 0)));
  EXPECT_THROW(combine_forecasts(data, {&a}, {nullptr}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace switchdyn
