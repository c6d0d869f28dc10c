// Segmentation, generation, forecasting and gap filling.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "datasets/errors.h"
#include "datasets/hide.h"
#include "datasets/pendulum.h"
#include "datasets/switching_linear.h"
#include "datasets/switching_oscillator.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/infer/generate.h"
#include "solvers/infer/inference.h"
#include "solvers/train/initialize.h"
#include "solvers/infer/segment.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {
namespace {

RowMatrix column(const std::vector<double>& v) {
  RowMatrix m(static_cast<long>(v.size()), 1);
  for (size_t i = 0; i < v.size(); ++i) m(static_cast<long>(i), 0) = v[i];
  return m;
}

TEST(GapFilling, LinearAndSplineAreExactOnALine) {
  std::vector<double> v;
  for (int t = 0; t < 20; ++t) v.push_back(3.0 - 0.5 * t);
  RowMatrix gappy = column(v);
  for (int t : {3, 4, 5, 11, 12}) gappy(t, 0) = std::nan("");
  const RowMatrix linear = fill_linear(gappy), spline = fill_cubic_spline(gappy);
  for (int t : {3, 4, 5, 11, 12}) {
    EXPECT_NEAR(linear(t, 0), v[t], 1e-12);
    EXPECT_NEAR(spline(t, 0), v[t], 1e-12);
  }
}

TEST(GapFilling, SplineBeatsLinearOnASmoothCurveAndEdgesHoldTheNearestValue) {
  std::vector<double> v;
  for (int t = 0; t < 60; ++t) v.push_back(std::sin(0.2 * t));
  RowMatrix gappy = column(v);
  const std::vector<int> hidden = {0, 1, 10, 11, 12, 13, 30, 31, 32, 59};
  for (int t : hidden) gappy(t, 0) = std::nan("");
  const RowMatrix linear = fill_linear(gappy), spline = fill_cubic_spline(gappy), held = fill_hold_last(gappy);
  double linear_error = 0, spline_error = 0;
  for (int t : {10, 11, 12, 13, 30, 31, 32}) {
    linear_error += std::pow(linear(t, 0) - v[t], 2);
    spline_error += std::pow(spline(t, 0) - v[t], 2);
    EXPECT_EQ(held(t, 0), t < 20 ? v[9] : v[29]);
  }
  EXPECT_LT(spline_error, 0.2 * linear_error);
  EXPECT_EQ(linear(0, 0), v[2]);
  EXPECT_EQ(spline(59, 0), v[58]);
}

TEST(GapFilling, ResidualInterpolationRestoresWhatTheReconstructionMisses) {
  // Truth = a reconstruction that misses a slow drift of the channel: interpolating the
  // observed residuals across a gap brings the drift back; observed entries stay as they are.
  const int frames = 50;
  RowMatrix truth(frames, 1), reconstruction(frames, 1);
  for (int t = 0; t < frames; ++t) {
    reconstruction(t, 0) = std::sin(0.3 * t);
    truth(t, 0) = reconstruction(t, 0) + 0.5 + 0.01 * t;
  }
  RowMatrix gappy = truth;
  for (int t = 20; t < 30; ++t) gappy(t, 0) = std::nan("");
  const RowMatrix filled = fill_with_residual_interpolation(gappy, reconstruction);
  for (int t = 20; t < 30; ++t) EXPECT_NEAR(filled(t, 0), truth(t, 0), 1e-12);
  EXPECT_EQ(filled(5, 0), truth(5, 0));
  RowMatrix never(frames, 1);
  never.setConstant(std::nan(""));
  EXPECT_EQ(fill_with_residual_interpolation(never, reconstruction), reconstruction);
}

// A residual that curves across the gap (what the reconstruction misses is a slow sine): the
// spline of the residual follows it, the linear interpolation of it cuts the chord; the data's
// own spline does not see the fast part the reconstruction carries.
TEST(GapFilling, ResidualSplineFollowsACurvedResidualThatLinearInterpolationCuts) {
  const int frames = 80;
  RowMatrix truth(frames, 1), reconstruction(frames, 1);
  for (int t = 0; t < frames; ++t) {
    reconstruction(t, 0) = std::sin(0.9 * t);
    truth(t, 0) = reconstruction(t, 0) + std::sin(0.08 * t);
  }
  RowMatrix gappy = truth;
  for (int t = 30; t < 45; ++t) gappy(t, 0) = std::nan("");
  const RowMatrix by_spline = fill_with_residual_spline(gappy, reconstruction);
  const RowMatrix by_line = fill_with_residual_interpolation(gappy, reconstruction);
  const RowMatrix data_spline = fill_cubic_spline(gappy);
  double spline_error = 0.0, line_error = 0.0, data_error = 0.0;
  for (int t = 30; t < 45; ++t) {
    spline_error = std::max(spline_error, std::abs(by_spline(t, 0) - truth(t, 0)));
    line_error = std::max(line_error, std::abs(by_line(t, 0) - truth(t, 0)));
    data_error = std::max(data_error, std::abs(data_spline(t, 0) - truth(t, 0)));
  }
  EXPECT_LT(spline_error, 0.02);
  EXPECT_GT(line_error, 5 * spline_error);
  EXPECT_GT(data_error, 0.5);
  EXPECT_EQ(by_spline(10, 0), truth(10, 0));  // observed entries as they are
  EXPECT_EQ(impute_missing(gappy, reconstruction), by_spline);  // the default imputer
  EXPECT_EQ(parse_imputer(to_string(Imputer::kResidualInterpolation)), Imputer::kResidualInterpolation);
  EXPECT_THROW(parse_imputer("spline"), InputError);
}

// The bridge: variance carry^2 a b / (a + b) inside a gap (a, b frames to its edges),
// carry^2 a beyond the last observation, on top of the reconstruction's variance; 0 where
// observed; a channel never observed keeps the reconstruction's sd.
TEST(GapFilling, ResidualInterpolationSdIsABrownianBridgeOnTopOfTheReconstructionSd) {
  const double nan = std::nan("");
  RowMatrix data(6, 2);
  data << 1, nan, nan, nan, nan, nan, nan, nan, 5, nan, nan, nan;
  const RowMatrix recon_sd = RowMatrix::Constant(6, 2, 0.5);
  Eigen::VectorXd carry(2);
  carry << 2.0, 3.0;
  const RowMatrix sd = residual_interpolation_sd(data, recon_sd, carry);
  EXPECT_EQ(sd(0, 0), 0.0);
  EXPECT_EQ(sd(4, 0), 0.0);
  const double bridge[] = {0.0, 3.0 / 4, 1.0, 3.0 / 4};  // frames 1-3 between 0 and 4
  for (int t = 1; t <= 3; ++t) EXPECT_NEAR(sd(t, 0), std::sqrt(0.25 + 4.0 * bridge[t]), 1e-12) << t;
  EXPECT_NEAR(sd(5, 0), std::sqrt(0.25 + 4.0 * 1), 1e-12) << "one frame past the last observation";
  for (int t = 0; t < 6; ++t) EXPECT_EQ(sd(t, 1), 0.5) << "never observed: the reconstruction's sd";
}

// A forecast keeps the last frame's residual on the channels observed there, and that
// residual's drift widens the sd as a random walk: variance (h + 1) carry^2 at step h.
TEST(Forecasting, CarriedResidualShiftsTheMeanAndItsDriftWidensTheSd) {
  Forecast f;
  f.mean = RowMatrix::Zero(3, 2);
  f.sd = RowMatrix::Constant(3, 2, 0.5);
  Eigen::RowVectorXd last(2), recon(2);
  last << 1.0, std::nan("");
  recon << 0.25, 0.0;
  Eigen::VectorXd carry(2);
  carry << 0.2, 0.2;
  Forecast drifting = f;
  carry_forecast_residual(last, recon, carry, &drifting);
  for (int h = 0; h < 3; ++h) {
    EXPECT_DOUBLE_EQ(drifting.mean(h, 0), 0.75);
    EXPECT_NEAR(drifting.sd(h, 0), std::sqrt(0.25 + (h + 1) * 0.04), 1e-12) << h;
    EXPECT_EQ(drifting.mean(h, 1), 0.0) << "not observed in the last frame: nothing carried";
    EXPECT_EQ(drifting.sd(h, 1), 0.5);
  }
  Forecast old_model = f;
  carry_forecast_residual(last, recon, Eigen::VectorXd(), &old_model);
  EXPECT_DOUBLE_EQ(old_model.mean(2, 0), 0.75);
  EXPECT_EQ(old_model.sd(2, 0), 0.5) << "no carry_sd: the sampled paths' sd as it was";
}

TEST(Segments, AgreeWithPerFrameStatesAndMinDurationRemovesFlickers) {
  const std::vector<int> states = {0, 0, 0, 1, 0, 0, 2, 2, 2, 2, 1, 1, 1, 1, 0};
  RowMatrix prob = RowMatrix::Constant(static_cast<long>(states.size()), 3, 0.1);
  for (size_t t = 0; t < states.size(); ++t) prob(static_cast<long>(t), states[t]) = 0.8;
  const std::vector<Segment> segments = segments_from_states(states, prob);
  std::vector<int> rebuilt;
  for (const Segment& s : segments) {
    for (int t = s.start; t <= s.end; ++t) rebuilt.push_back(s.state);
    EXPECT_NEAR(s.mean_posterior, 0.8, 1e-12);
  }
  EXPECT_EQ(rebuilt, states);
  ASSERT_EQ(segments.size(), 6u);

  const std::vector<int> cleaned = enforce_min_duration(states, prob, 3);
  for (const Segment& s : segments_from_states(cleaned, prob)) EXPECT_GE(s.duration(), 3);
  EXPECT_EQ(cleaned[3], 0);                       // the one-frame flicker joins its neighbours
  EXPECT_EQ(std::vector<int>(cleaned.begin() + 6, cleaned.begin() + 10), std::vector<int>(4, 2));  // long runs stay

  const auto summary = summarize_segments({segments}, 3);
  EXPECT_NEAR(summary[2].share, 4.0 / 15, 1e-12);
  EXPECT_EQ(summary[1].visits, 2);
  EXPECT_NEAR(summary[1].mean_duration, 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(summary[1].median_duration, 2.5);  // runs of 1 and 4 frames
  EXPECT_DOUBLE_EQ(summary[0].median_duration, 2.0);  // runs of 3, 2 and 1 frames
  const auto with_unused = summarize_segments({segments}, 4);
  ASSERT_EQ(with_unused.size(), 4u) << "a state without frames keeps its row";
  EXPECT_EQ(with_unused[3].visits, 0);
  EXPECT_EQ(with_unused[3].share, 0.0);
  EXPECT_EQ(with_unused[3].median_duration, 0.0);
}

TEST(Segments, NormalizedMutualInformationAndMatchedAccuracyIgnoreLabelNames) {
  const std::vector<int> a = {0, 0, 1, 1, 2, 2, 0, 1};
  const std::vector<int> renamed = {2, 2, 0, 0, 1, 1, 2, 0};
  EXPECT_NEAR(normalized_mutual_information(a, renamed), 1.0, 1e-12);
  EXPECT_NEAR(matched_accuracy(renamed, a, 3, 3), 1.0, 1e-12);
  const std::vector<int> x = {0, 1, 0, 1, 0, 1, 0, 1}, y = {0, 0, 1, 1, 0, 0, 1, 1};
  EXPECT_NEAR(normalized_mutual_information(x, y), 0.0, 1e-12);
  EXPECT_NEAR(matched_accuracy(x, y, 2, 2), 0.5, 1e-12);
}

// A small random model with a few frames, for brute-force checks.
struct SmallModel {
  GenerativeParams params;
  VariationalParams posterior;
};

SmallModel small_model(uint64_t seed) {
  ModelConfig c;
  c.num_states = 2;
  c.latent_dim = 2;
  c.lags = {1};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.7);
  SmallModel m{GenerativeParams::zeros(c, 2), {}};
  for (auto* blocks : {&m.params.transition, &m.params.switch_weights, &m.params.switch_bias}) {
    for (auto& b : *blocks) {
      for (double& v : b) v = normal(rng);
    }
  }
  for (double& v : m.params.initial_state_logits) v = normal(rng);
  const int frames = 7;
  m.posterior.mean = RowMatrix::NullaryExpr(frames, 2, [&]() { return normal(rng); });
  m.posterior.log_sd = RowMatrix::Zero(frames, 2);
  m.posterior.state_prob = RowMatrix::Constant(frames, 2, 0.5);
  return m;
}

TEST(Viterbi, FindsTheBestStateSequenceByExhaustiveSearch) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SmallModel m = small_model(seed);
    const VariationalParams& q = m.posterior;
    const int frames = q.num_frames();
    auto log_score = [&](const std::vector<int>& s) {
      const Eigen::VectorXd logits = Eigen::Map<const Eigen::VectorXd>(m.params.initial_state_logits.data(), 2);
      double total = logits(s[0]) - std::log(logits.array().exp().sum());
      for (int t = 1; t < frames; ++t) {
        total += std::log(switch_probabilities(m.params, q.mean.row(t - 1).data())(s[t - 1], s[t]));
        const double* lagged[] = {q.mean.row(t - 1).data()};
        total += expected_transition_log_density(m.params, s[t], q.mean.row(t).data(), q.log_sd.row(t).data(), lagged);
      }
      return total;
    };
    std::vector<int> best, s(frames);
    double best_score = -1e300;
    for (int code = 0; code < (1 << frames); ++code) {
      for (int t = 0; t < frames; ++t) s[t] = (code >> t) & 1;
      const double score = log_score(s);
      if (score > best_score) {
        best_score = score;
        best = s;
      }
    }
    EXPECT_EQ(viterbi_states(m.params, q), best) << "seed " << seed;
  }
}

// The posterior mean, corrected by interpolated residuals (impute_missing's default, the
// residual spline) or not, beats linear interpolation and the cubic spline on a smooth signal.
TEST(Imputation, HiddenPendulumEntriesBeatLinearInterpolationAndSplines) {
  PendulumOptions o;
  o.num_frames = 300;
  o.noise_sd = 0.005;
  const Sequence all = simulate_pendulum(o);
  Sequence train = all, test = all;
  train.values = all.values.topRows(150);
  test.values = all.values.bottomRows(150);
  HideOptions hide;
  hide.fraction = 0.15;
  hide.min_length = 2;
  hide.max_length = 6;
  hide.seed = 4;
  const HiddenSequence hidden = hide_entries(test, hide);
  const RowMatrix truth = hidden.mask.select(test.values, RowMatrix::Constant(150, 2, std::nan("")));
  const double linear = error_sums(truth, fill_linear(hidden.sequence.values)).rmse();
  const double spline = error_sums(truth, fill_cubic_spline(hidden.sequence.values)).rmse();
  std::vector<double> residual_spline_errors;
  for (int seed = 0; seed < 5; ++seed) {
    FitOptions fit_options;
    fit_options.seed = seed;
    const FitResult fit = fit_model({train}, ModelConfig(), fit_options);
    InferenceRun run = run_inference(fit.model, {hidden.sequence}, PredictionProtocol::kSmoothed, InferOptions());
    score_imputation({test}, {hidden.mask}, &run);
    const RowMatrix& reconstruction = run.sequences.front().reconstruction.mean;
    const RowMatrix by_default = impute_missing(hidden.sequence.values, reconstruction);
    const double default_error = error_sums(truth, by_default).rmse();
    residual_spline_errors.push_back(default_error);
    EXPECT_NEAR(default_error, run.spline_imputation_error.rmse(), 1e-12);
    EXPECT_LT(default_error, linear) << "seed " << seed;
    if (seed > 0) continue;
    const double model = run.imputation_error.rmse();
    EXPECT_GT(run.imputation_error.count, 30);
    EXPECT_LT(model, linear);
    EXPECT_LT(model, spline);
    EXPECT_EQ(run.corrected_imputation_error.count, run.imputation_error.count);
    // Here the reconstruction is nearly exact and the residual mostly noise, which the linear
    // residual averages across the gap and the spline through it follows: the linear residual is
    // the more accurate (measured 0.0063 against 0.0103 on seed 0; both far below the data's own
    // interpolation).
    EXPECT_LT(run.corrected_imputation_error.rmse(), default_error);
    EXPECT_EQ(error_sums(truth, impute_missing(hidden.sequence.values, reconstruction, Imputer::kPosteriorMean)).rmse(), model);
    // Observed entries are kept as they are.
    for (long t = 0; t < by_default.rows(); ++t) {
      for (long c = 0; c < by_default.cols(); ++c) {
        if (!std::isnan(hidden.sequence.values(t, c))) EXPECT_EQ(by_default(t, c), hidden.sequence.values(t, c));
      }
    }
  }
  // Through the residual's noise the residual spline is only somewhat better than the spline of
  // the data, and not on every fit: measured 0.0092-0.0103 against 0.0101 over seeds 0-5 (5 of
  // 6 below it). Its median over the seeds is the claim.
  std::nth_element(residual_spline_errors.begin(), residual_spline_errors.begin() + 2, residual_spline_errors.end());
  EXPECT_LT(residual_spline_errors[2], spline);
}

// Angle advanced per step by a 2-D latent path, averaged (the oscillator's angular speed).
double mean_angular_step(const RowMatrix& path) {
  double total = 0.0;
  for (long t = 1; t < path.rows(); ++t) {
    total += std::abs(std::remainder(std::atan2(path(t, 1), path(t, 0)) - std::atan2(path(t - 1, 1), path(t - 1, 0)), 2 * M_PI));
  }
  return total / (path.rows() - 1);
}

TEST(Generate, HoldingAStateReproducesThatRegimesDynamics) {
  SwitchingOscillatorOptions o;
  o.num_frames = 600;
  o.num_channels = 2;
  o.radii = {1.0, 1.0};
  const LabelledSequence data = simulate_switching_oscillator(o);
  ModelConfig config;
  config.transition = TransitionType::kLinear;
  const FitResult fit = fit_model({data.sequence}, config, FitOptions());
  // Each state, held, turns the latent at the speed of the regime it was matched to.
  const std::vector<int> states = most_likely_states(fit.posteriors[0].state_prob);
  const VariationalParams& q = fit.posteriors[0];
  std::vector<double> speeds;
  for (int s = 0; s < 2; ++s) {
    GenerateOptions g;
    g.steps = 40;
    g.fixed_state = s;
    const GeneratedPaths paths = roll_dynamics(fit.model.params, q.mean.topRows(2), q.state_prob.row(1).transpose(), g);
    // Measure the angle in data space, where the oscillator's phase is defined.
    const RowMatrix frames = fit.model.normalization.invert(latents_to_frames(fit.model.params, paths.mean_latents));
    speeds.push_back(mean_angular_step(frames));
  }
  // Which regime each state stands for, by majority over the frames.
  for (int s = 0; s < 2; ++s) {
    int votes[2] = {0, 0};
    for (size_t t = 0; t < states.size(); ++t) {
      if (states[t] == s) ++votes[data.labels[t]];
    }
    const double expected = o.angular_speeds[votes[1] > votes[0] ? 1 : 0];
    EXPECT_NEAR(speeds[s], expected, 0.25 * expected) << "state " << s;
  }
  EXPECT_GT(matched_accuracy(states, data.labels, 2, 2), 0.9);
}

// With lags {1,2} one gated network can follow both of the oscillator's regimes, so at the
// default initial confidence the states split them arbitrarily; a confident initial
// assignment held through a warm-up keeps the regimes the first-order discovery found.
TEST(Segments, ConfidentInitialStatesWithWarmUpFollowTheOscillatorsRegimes) {
  SwitchingOscillatorOptions o;
  o.num_frames = 600;
  o.seed = 1;
  const LabelledSequence train = simulate_switching_oscillator(o);
  o.seed = 2;
  const LabelledSequence test = simulate_switching_oscillator(o);
  FitOptions options;
  options.prefit = Prefit::kNone;
  options.initial_state_confidence = 0.999;
  options.state_warmup_rounds = 40;
  const FitResult fit = fit_model({train.sequence}, ModelConfig(), options);
  EXPECT_NEAR(fit.posteriors[0].state_prob.maxCoeff(), 1.0, 1e-2);
  const InferenceRun run = run_inference(fit.model, {test.sequence}, PredictionProtocol::kSmoothed, InferOptions());
  EXPECT_GT(matched_accuracy(most_likely_states(run.sequences[0].posterior.state_prob), test.labels, 2, 2), 0.95);
}

// Data from the switching linear class itself (three rotation speeds, sticky switching):
// with q(s) a Markov chain (forward-backward) the fitted states follow the true regimes on a
// held-out sequence; with eq. 7's independent forward sweep the middle regime is shared out
// between the others (measured: 0.58-0.79 against 0.87-0.995 over five data seeds and every
// transition type, docs/results.md).
// The paper's states (q(s) from the transition densities): the chain posterior recovers the
// regimes, the paper's independent frames much less well. The default state layer recovers them
// too (with the chain posterior).
TEST(Segments, ChainPosteriorRecoversTheSwitchingLinearRegimes) {
  for (uint64_t seed : {0, 3}) {
    SwitchingLinearOptions o;
    o.seed = 2 * seed;
    o.map_seed = seed;
    const LabelledSequence train = simulate_switching_linear(o);
    o.seed = 2 * seed + 1;
    const LabelledSequence test = simulate_switching_linear(o);
    ModelConfig config;
    config.num_states = 3;
    config.transition = TransitionType::kLinear;
    double accuracy[2][2];
    for (StateSource source : {StateSource::kDynamics, StateSource::kData}) {
      for (StatePosterior family : {StatePosterior::kFiltered, StatePosterior::kChain}) {
        FitOptions options;
        options.seed = seed;
        options.state_posterior = family;
        options.states_from = source;
        const FitResult fit = fit_model({train.sequence}, config, options);
        InferOptions infer;
        infer.state_posterior = family;
        const InferenceRun run = run_inference(fit.model, {test.sequence}, PredictionProtocol::kSmoothed, infer);
        accuracy[source == StateSource::kData][family == StatePosterior::kChain] =
            matched_accuracy(most_likely_states(run.sequences[0].posterior.state_prob), test.labels, 3, 3);
      }
    }
    const double* paper = accuracy[0];
    EXPECT_GT(paper[1], 0.85) << "seed " << seed << " (filtered: " << paper[0] << ")";
    EXPECT_GT(paper[1], paper[0] + 0.08) << "seed " << seed;
    EXPECT_GT(accuracy[1][1], 0.95) << "seed " << seed << ", state layer";
  }
}

TEST(Forecast, SampledPathsGiveAMeanNearTheDeterministicRollAndAGrowingSd) {
  PendulumOptions o;
  o.num_frames = 200;
  o.noise_sd = 0.01;
  const FitResult fit = fit_model({simulate_pendulum(o)}, ModelConfig(), FitOptions());
  const VariationalParams& q = fit.posteriors[0];
  const Forecast f = forecast_from(fit.model.params, q.mean.bottomRows(2), q.state_prob.bottomRows(1).transpose(), 30, 300, 1);
  ASSERT_EQ(f.mean.rows(), 30);
  EXPECT_LT(f.sd.row(0).mean(), f.sd.row(29).mean());
  EXPECT_TRUE(f.mean.allFinite());
}

}  // namespace
}  // namespace switchdyn
