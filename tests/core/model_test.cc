// Masking, model files and the fitted model end to end.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "ceres_model/reconstruction_cost.h"
#include "ceres_model/transition.h"
#include "datasets/errors.h"
#include "datasets/pendulum.h"
#include "solvers/runtime/allocator.h"
#include "solvers/train/checkpoint.h"
#include "solvers/variational/elbo.h"
#include "solvers/variational/elbo_problem.h"
#include "solvers/train/fit.h"
#include "solvers/infer/inference.h"
#include "solvers/train/initialize.h"
#include "solvers/train/prefit.h"
#include "solvers/train/rounds.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/model/model_io.h"
#include "solvers/infer/predict.h"

namespace switchdyn {
namespace {

Sequence short_pendulum(int frames, uint64_t seed = 0) {
  PendulumOptions o;
  o.num_frames = frames;
  o.noise_sd = 0.01;
  o.seed = seed;
  return simulate_pendulum(o);
}

FitOptions quick_fit() {
  FitOptions o;
  o.max_rounds = 15;
  o.min_rounds = 5;
  return o;
}

// Cost of an ElboProblem at its current parameters (0.5 sum r^2).
double problem_cost(ElboProblem& elbo) {
  double cost = 0.0;
  elbo.problem().Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

TEST(Masking, MissingEntryRemovesExactlyItsOwnReconstructionTerms) {
  const Sequence s = short_pendulum(40);
  const FitResult fit = fit_model({s}, ModelConfig(), quick_fit());
  RowMatrix full = fit.model.normalization.apply(s.values);
  RowMatrix masked = full;
  const int t = 17, d = 1;
  masked(t, d) = std::nan("");
  GenerativeParams params = fit.model.params;
  VariationalParams q = fit.posteriors[0];
  const RowMatrix noise = RowMatrix::Zero(full.rows(), 2);

  ElboProblem with_full(&params, {{&full, &q, &noise, 0, -1}}, {});
  ElboProblem with_mask(&params, {{&masked, &q, &noise, 0, -1}}, {});
  // The entry's own terms: the mean residual and its K variance residuals, by hand.
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  const double sd = params.obs_sd;
  double own = 0.5 * std::pow((full(t, d) - w.row(d).dot(q.mean.row(t)) - b(d)) / sd, 2);
  for (int c = 0; c < 2; ++c) own += 0.5 * std::pow(std::exp(q.log_sd(t, c)) * w(d, c) / sd, 2);
  EXPECT_NEAR(problem_cost(with_full) - problem_cost(with_mask), own, 1e-9 * (1 + own));

  const ElboTerms a = evaluate_elbo(params, full, q, q.mean), m = evaluate_elbo(params, masked, q, q.mean);
  EXPECT_EQ(a.observed - m.observed, 1);
  EXPECT_NEAR(a.gaussian_kl, m.gaussian_kl, 1e-12);
}

TEST(Masking, MissingValuesNeverReachTheFit) {
  // Two copies of the data that differ only in entries that are missing in both: the fits are
  // bit-identical, and the missing entries are filled close to the truth.
  Sequence truth = short_pendulum(120);
  Sequence a = truth;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> frame(5, 115);
  std::vector<std::pair<int, int>> hidden;
  for (int i = 0; i < 12; ++i) hidden.push_back({frame(rng), i % 2});
  for (auto [t, d] : hidden) a.values(t, d) = std::nan("");
  const FitResult fit = fit_model({a}, ModelConfig(), quick_fit());
  const FitResult again = fit_model({a}, ModelConfig(), quick_fit());
  EXPECT_EQ(serialize_model(fit.model), serialize_model(again.model));

  const Prediction recon = reconstruct(fit.model.params, fit.posteriors[0]);
  const RowMatrix filled = fit.model.normalization.invert(recon.mean);
  double worst = 0.0;
  for (auto [t, d] : hidden) worst = std::max(worst, std::abs(filled(t, d) - truth.values(t, d)));
  EXPECT_LT(worst, 0.1) << "missing entries filled far from the truth (pendulum of length 1)";
}

TEST(ModelFile, SaveLoadRoundTripReproducesPredictionsExactly) {
  const Sequence s = short_pendulum(60);
  const FitResult fit = fit_model({s}, ModelConfig(), quick_fit());
  const std::string path = std::string(SWITCHDYN_TEST_TMP) + "/roundtrip.sdm";
  std::filesystem::create_directories(SWITCHDYN_TEST_TMP);
  save_model(fit.model, path);
  const Model loaded = load_model(path);
  EXPECT_EQ(serialize_model(loaded), serialize_model(fit.model));
  const Sequence test = short_pendulum(50, 9);
  const InferOptions options;
  const InferenceRun before = run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, options);
  const InferenceRun after = run_inference(loaded, {test}, PredictionProtocol::kSmoothed, options);
  EXPECT_EQ(before.sequences[0].prediction.mean, after.sequences[0].prediction.mean);
  EXPECT_EQ(before.sequences[0].prediction.sd, after.sequences[0].prediction.sd);
  EXPECT_EQ(before.sequences[0].posterior.state_prob, after.sequences[0].posterior.state_prob);
}

TEST(Inference, LikelihoodsAreInTheDataUnitsAndPooledOverFrames) {
  const Sequence s = short_pendulum(60);
  const FitResult fit = fit_model({s}, ModelConfig(), quick_fit());
  const Sequence a = short_pendulum(40, 3), b = short_pendulum(30, 4);
  const InferenceRun run = run_inference(fit.model, {a, b}, PredictionProtocol::kFiltered, InferOptions());
  const int lag = fit.model.config().max_lag();
  const Eigen::VectorXd& density = run.sequences[0].log_density;
  ASSERT_EQ(density.size(), a.num_frames());
  for (int t = 0; t < a.num_frames(); ++t) EXPECT_EQ(std::isnan(density(t)), t < lag) << "frame " << t;
  const double pooled_elbo = (run.sequences[0].elbo + run.sequences[1].elbo) / (a.num_frames() + b.num_frames());
  EXPECT_NEAR(elbo_per_frame(run), pooled_elbo, 1e-12);
  const double pooled_density = (density.tail(a.num_frames() - lag).sum() +
                                 run.sequences[1].log_density.tail(b.num_frames() - lag).sum()) /
                                (a.num_frames() + b.num_frames() - 2 * lag);
  EXPECT_NEAR(predictive_log_density_per_frame(run), pooled_density, 1e-12);
  EXPECT_EQ(run_inference(fit.model, {a}, PredictionProtocol::kSmoothed, InferOptions()).sequences[0].log_density.size(), 0);

  // The same data in units half as large, with the model's normalisation scaled to match (by a
  // power of two: exactly, so the normalised problem is the same to the bit): every density of x
  // loses log 2 per observed entry.
  Model rescaled = fit.model;
  rescaled.normalization.offset *= 2.0;
  rescaled.normalization.scale *= 2.0;
  Sequence doubled = a;
  doubled.values *= 2.0;
  const InferenceRun run2 = run_inference(rescaled, {doubled}, PredictionProtocol::kFiltered, InferOptions());
  // (Against `a` inferred alone: the rounds of a joint inference run until all its sequences converge.)
  const InferenceRun alone = run_inference(fit.model, {a}, PredictionProtocol::kFiltered, InferOptions());
  const double per_frame = a.num_channels() * std::log(2.0);
  EXPECT_NEAR(run2.sequences[0].elbo, alone.sequences[0].elbo - a.num_frames() * per_frame, 1e-9);
  for (int t = lag; t < a.num_frames(); ++t) {
    EXPECT_NEAR(run2.sequences[0].log_density(t), alone.sequences[0].log_density(t) - per_frame, 1e-9);
  }
}

TEST(ModelFile, CorruptedTruncatedAndFutureFilesAreRejectedClearly) {
  const FitResult fit = fit_model({short_pendulum(40)}, ModelConfig(), quick_fit());
  const std::string text = serialize_model(fit.model);
  auto message = [](const std::string& contents) {
    try {
      deserialize_model(contents, "m.sdm");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string corrupted = text;
  corrupted[text.find("obs_sd ") + 8] ^= 1;  // flip one digit
  EXPECT_NE(message(corrupted).find("checksum mismatch"), std::string::npos) << message(corrupted);
  EXPECT_NE(message(text.substr(0, text.size() / 2)).find("truncated"), std::string::npos);
  std::string future = text;
  const std::string current = "switchdyn-model " + std::to_string(kModelFormatVersion);
  future.replace(future.find(current), current.size(), "switchdyn-model 9");
  EXPECT_NE(message(future).find("newer"), std::string::npos) << message(future);
  EXPECT_NE(message("hello\n").find("not a switchdyn model"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
}

// FNV-1a 64 over the text before the checksum line, as model files end (written here again so
// that the test can make a version-1 file).
std::string with_checksum(const std::string& body) {
  uint64_t hash = 1469598103934665603ULL;
  for (unsigned char c : body) hash = (hash ^ c) * 1099511628211ULL;
  char line[64];
  std::snprintf(line, sizeof line, "checksum %016llx\n", static_cast<unsigned long long>(hash));
  return body + line;
}

// `text` (a current model file) as a file of an older format `version`: without the lines
// starting with `removed`, checksum renewed.
std::string older_format(const std::string& text, int version, const std::vector<std::string>& removed) {
  std::string body = text.substr(0, text.rfind("checksum "));
  const std::string now = "switchdyn-model " + std::to_string(kModelFormatVersion);
  body.replace(body.find(now), now.size(), "switchdyn-model " + std::to_string(version));
  for (const std::string& key : removed) {
    const size_t at = body.find("\n" + key);
    if (at != std::string::npos) body.erase(at + 1, body.find('\n', at + 1) - at);
  }
  return with_checksum(body);
}

// A fit records residual-carry's own sd; files of format version 1 (before it) still load,
// and their residual-carry predictions report the latent predictor's sd as they did.
TEST(ModelFile, CarrySdIsSavedAndVersionOneFilesWithoutItStillLoad) {
  const FitResult fit = fit_model({short_pendulum(60)}, ModelConfig(), quick_fit());
  ASSERT_EQ(fit.model.carry_sd.size(), 2);
  EXPECT_TRUE((fit.model.carry_sd.array() > 0).all());
  const std::string text = serialize_model(fit.model);
  EXPECT_EQ(deserialize_model(text, "m.sdm").carry_sd, fit.model.carry_sd);

  const Model old = deserialize_model(older_format(text, 1, {"carry_sd ", "error_autocorrelation "}), "old.sdm");
  EXPECT_EQ(old.carry_sd.size(), 0);
  const Sequence test = short_pendulum(50, 9);
  const InferenceRun carry =
      run_inference(old, {test}, PredictionProtocol::kSmoothed, InferOptions(), Predictor::kCorrected);
  const InferenceRun latent =
      run_inference(old, {test}, PredictionProtocol::kSmoothed, InferOptions(), Predictor::kLatent);
  EXPECT_EQ(carry.sequences[0].prediction.sd, latent.sequences[0].prediction.sd);
  const InferenceRun now =
      run_inference(fit.model, {test}, PredictionProtocol::kSmoothed, InferOptions(), Predictor::kCorrected);
  EXPECT_NE(now.sequences[0].prediction.sd, carry.sequences[0].prediction.sd);

  // A version-1 file may not carry the field, nor a file a malformed one.
  EXPECT_THROW(deserialize_model(older_format(text, 1, {"error_autocorrelation "}), "m.sdm"), InputError);
  std::string short_field = text.substr(0, text.rfind("checksum "));
  short_field.replace(short_field.find("carry_sd 2 "), 11, "carry_sd 1 ");
  EXPECT_THROW(deserialize_model(with_checksum(short_field), "m.sdm"), InputError);
}

// The corrected predictor's rho is saved with the model; format-2 files (before it) load with
// rho = 0, and their corrected predictions are residual-carry's.
TEST(ModelFile, ErrorAutocorrelationIsSavedAndVersionTwoFilesWithoutItStillLoad) {
  const FitResult fit = fit_model({short_pendulum(60)}, ModelConfig(), quick_fit());
  const std::string text = serialize_model(fit.model);
  ASSERT_NE(text.find("error_autocorrelation "), std::string::npos);
  EXPECT_EQ(deserialize_model(text, "m.sdm").error_autocorrelation, fit.model.error_autocorrelation);
  EXPECT_LT(std::abs(fit.model.error_autocorrelation), 1.0);

  Model v2 = deserialize_model(older_format(text, 2, {"error_autocorrelation "}), "v2.sdm");
  EXPECT_EQ(v2.error_autocorrelation, 0.0);
  const Sequence test = short_pendulum(50, 9);
  const InferenceRun corrected =
      run_inference(v2, {test}, PredictionProtocol::kSmoothed, InferOptions(), Predictor::kCorrected);
  const InferenceRun carry =
      run_inference(v2, {test}, PredictionProtocol::kSmoothed, InferOptions(), Predictor::kResidualCarry);
  EXPECT_EQ(corrected.sequences[0].prediction.mean, carry.sequences[0].prediction.mean);
  EXPECT_EQ(corrected.sequences[0].prediction.sd, carry.sequences[0].prediction.sd);

  // A format-3 file must carry the field, in (-1, 1).
  std::string body = text.substr(0, text.rfind("checksum "));
  const size_t at = body.find("\nerror_autocorrelation ");
  EXPECT_THROW(deserialize_model(older_format(text, 3, {"error_autocorrelation "}), "m.sdm"), InputError);
  body.replace(at + 1, body.find('\n', at + 1) - at - 1, "error_autocorrelation 1");
  try {
    deserialize_model(with_checksum(body), "m.sdm");
    FAIL() << "rho = 1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("error_autocorrelation must lie in (-1, 1)"), std::string::npos) << e.what();
  }
}

// rho^(t-a) e_a added, a the channel's last row with an error; the sd shrinks by
// sqrt(1 - rho^(2 (t-a))) where a correction is made and stays where none is.
TEST(Prediction, CorrectionAddsTheDecayedLastErrorAndShrinksTheSd) {
  const double nan = std::nan("");
  RowMatrix prediction = RowMatrix::Zero(5, 2), data(5, 2), sd = RowMatrix::Ones(5, 2);
  data << 9, 9,  // row 0: before first_row, never an error
      2, 1,      //
      4, nan,    // channel 1 unobserved: its last error stays that of row 1
      1, nan,    //
      0, 3;
  const RowMatrix out = correct_prediction_errors(prediction, data, 0.5, 1, &sd);
  EXPECT_EQ(out(1, 0), 0.0) << "no error before row 1";
  EXPECT_DOUBLE_EQ(out(2, 0), 0.5 * 2);
  EXPECT_DOUBLE_EQ(out(3, 0), 0.5 * 4);
  EXPECT_DOUBLE_EQ(out(4, 0), 0.5 * 1);
  EXPECT_DOUBLE_EQ(out(3, 1), 0.25 * 1) << "two rows on from the last error";
  EXPECT_DOUBLE_EQ(out(4, 1), 0.125 * 1);
  EXPECT_EQ(sd(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(sd(2, 0), std::sqrt(1 - 0.25));
  EXPECT_DOUBLE_EQ(sd(4, 1), std::sqrt(1 - 0.125 * 0.125));
  EXPECT_EQ(correct_prediction_errors(prediction, data, 0.0, 1), prediction) << "rho = 0: residual-carry itself";
}

// With a zero emission, residual-carry is persistence, its errors the data's increments: for
// increments that follow an AR(1) process the estimate is that process's coefficient; for
// ever-growing increments it is clipped below 1.
TEST(Prediction, ErrorAutocorrelationRecoversTheLagOneCoefficientOfTheErrors) {
  ModelConfig config;
  config.num_states = 1;
  const GenerativeParams params = GenerativeParams::zeros(config, 2);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  const int frames = 20000;
  RowMatrix x(frames, 2);
  double increment[2] = {0, 0};
  for (int t = 0; t < frames; ++t) {
    for (int c = 0; c < 2; ++c) {
      increment[c] = 0.6 * increment[c] + normal(rng);
      x(t, c) = (t ? x(t - 1, c) : 0.0) + increment[c];
    }
  }
  x(100, 1) = std::nan("");  // a gap: the pairs across it are left out
  const VariationalParams q{RowMatrix::Zero(frames, config.latent_dim), RowMatrix::Zero(frames, config.latent_dim),
                            RowMatrix::Ones(frames, 1)};
  EXPECT_NEAR(carried_error_autocorrelation(params, {&x}, {q}), 0.6, 0.02);
  RowMatrix ramp(50, 2);
  for (int t = 0; t < 50; ++t) ramp.row(t).setConstant(0.5 * t * t);
  const VariationalParams q_ramp{RowMatrix::Zero(50, config.latent_dim), RowMatrix::Zero(50, config.latent_dim),
                                 RowMatrix::Ones(50, 1)};
  EXPECT_EQ(carried_error_autocorrelation(params, {&ramp}, {q_ramp}), kMaxErrorAutocorrelation);
}

// carried_residual_sd: with W = 0 and b = 0 the residual is the data itself, so the result
// is the rms of each channel's change since its last observed frame.
TEST(Prediction, CarriedResidualSdIsTheRmsChangeOfTheResidualSinceTheLastObservation) {
  ModelConfig config;
  config.num_states = 1;
  config.latent_dim = 1;
  config.lags = {1};
  GenerativeParams params = GenerativeParams::zeros(config, 2);
  params.obs_sd = 0.5;
  const double nan = std::nan("");
  RowMatrix x(4, 2);
  x << 0, 1, 1, nan, 3, 2, 6, 2;  // channel 1: changes 1 (across the gap) and 0
  VariationalParams q{RowMatrix::Zero(4, 1), RowMatrix::Zero(4, 1), RowMatrix::Ones(4, 1)};
  const Eigen::VectorXd sd = carried_residual_sd(params, {&x}, {q});
  EXPECT_NEAR(sd(0), std::sqrt((1.0 + 4.0 + 9.0) / 3.0), 1e-12);
  EXPECT_NEAR(sd(1), std::sqrt(0.5), 1e-12);
  RowMatrix once = RowMatrix::Constant(4, 2, nan);
  once(2, 1) = 1.0;
  EXPECT_NEAR(carried_residual_sd(params, {&once}, {q})(1), 0.5, 1e-12) << "never observed twice: the observation sd";
}

TEST(Metrics, CalibrationCountsTheEntriesInsideTheBandAndTheStandardisedError) {
  RowMatrix truth(3, 2), mean = RowMatrix::Zero(3, 2), sd = RowMatrix::Ones(3, 2);
  truth << 9, 9, 1, -3, 0.5, std::nan("");
  sd(2, 0) = 0.25;  // z = 2: outside
  const CalibrationSums c = calibration_sums(truth, mean, sd, 1);  // row 0 not scored
  EXPECT_EQ(c.count, 3);
  EXPECT_EQ(c.within_95, 1);
  EXPECT_NEAR(c.z_rms(), std::sqrt((1.0 + 9.0 + 4.0) / 3.0), 1e-12);
  EXPECT_TRUE(std::isnan(CalibrationSums().coverage_95()));
}

TEST(Metrics, ConstantVelocityExtrapolatesTheLastTwoObservedValues) {
  const double nan = std::nan("");
  RowMatrix x(5, 2);
  x << 1, 0,  //
      3, nan,  //
      5, 4,    // channel 1: 0 at frame 0, 4 at frame 2 (slope 2 across the gap)
      7, nan,  //
      2, 9;
  const RowMatrix f = constant_velocity_forecast(x);
  EXPECT_TRUE(std::isnan(f(0, 0)));
  EXPECT_DOUBLE_EQ(f(1, 0), 1.0) << "one value seen: persistence";
  EXPECT_DOUBLE_EQ(f(2, 0), 5.0);
  EXPECT_DOUBLE_EQ(f(3, 0), 7.0);
  EXPECT_DOUBLE_EQ(f(4, 0), 9.0);
  EXPECT_DOUBLE_EQ(f(2, 1), 0.0);
  EXPECT_DOUBLE_EQ(f(3, 1), 6.0) << "slope of the two observed values, one frame on";
  EXPECT_DOUBLE_EQ(f(4, 1), 8.0) << "two frames on from the last observed value";
  // On a straight line it is exact, where persistence is not.
  EXPECT_EQ(error_sums(x.col(0).head(4), constant_velocity_forecast(x.col(0).head(4)), 2).squared_error, 0.0);
}

// The CLI and the benchmarks rely on it to keep freed solver memory for the next solve; where
// the allocator is glibc's, the setting must take (it once compiled to a silent no-op).
TEST(Allocator, RetainFreedMemoryTakesEffectOnGlibc) {
  EXPECT_EQ(retain_freed_memory(), kGlibcAllocator);
#if defined(__GLIBC__) && !defined(SWITCHDYN_SANITIZER_ALLOCATOR)
  EXPECT_TRUE(kGlibcAllocator) << "a glibc build without AddressSanitizer";
#endif
}

TEST(Inference, RejectsDataWhoseChannelsDoNotMatchTheModel) {
  const FitResult fit = fit_model({short_pendulum(40)}, ModelConfig(), quick_fit());
  Sequence other = short_pendulum(40);
  other.columns = {"x", "z"};
  try {
    run_inference(fit.model, {other}, PredictionProtocol::kSmoothed, InferOptions());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'z'"), std::string::npos) << e.what();
  }
}

TEST(Fit, RejectsSequencesTooShortForTheLags) {
  ModelConfig config;
  config.lags = {1, 12};
  EXPECT_THROW(fit_model({short_pendulum(10)}, config, quick_fit()), InputError);
}

// --learn-initial-priors moves the start-of-sequence priors under either strategy, and only
// when asked (the joint strategy once dropped the option on the way to its problem).
TEST(Fit, LearnsTheInitialPriorsOnlyWhenAskedUnderEitherStrategy) {
  for (SolveStrategy strategy : {SolveStrategy::kAlternating, SolveStrategy::kJoint}) {
    for (bool learn : {false, true}) {
      FitOptions o = quick_fit();
      o.max_rounds = o.min_rounds = 3;
      o.strategy = strategy;
      o.learn_initial_priors = learn;
      FitOptions held = o;
      held.max_rounds = held.min_rounds = 1;  // initial priors are set before round 1 and kept when held
      const FitResult fit = fit_model({short_pendulum(60)}, ModelConfig(), o);
      const FitResult reference = fit_model({short_pendulum(60)}, ModelConfig(), held);
      double moved = 0.0;
      for (size_t t = 0; t < fit.model.params.initial_latent.size(); ++t) {
        for (size_t i = 0; i < fit.model.params.initial_latent[t].size(); ++i) {
          moved += std::abs(fit.model.params.initial_latent[t][i] - reference.model.params.initial_latent[t][i]);
        }
      }
      if (learn) {
        EXPECT_GT(moved, 1e-6) << to_string(strategy);
      } else {
        EXPECT_EQ(moved, 0.0) << to_string(strategy);
      }
    }
  }
}

// The linear pre-fit's way into and out of the linear model: a gated or Table 1 network planted
// from a linear fit computes that fit's transition exactly (the switch between them changes
// nothing), and the linear part read back is what was planted.
TEST(Fit, LinearPrefitPlantsTheLinearModelIntoTheNetworkExactly) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 0.5);
  for (TransitionType type : {TransitionType::kGated, TransitionType::kMlp}) {
    ModelConfig config;
    config.transition = type;
    config.latent_dim = 3;
    const GenerativeParams network = GenerativeParams::zeros(config, 4);
    GenerativeParams linear = linear_part_of(network);
    ASSERT_EQ(linear.config.transition, TransitionType::kLinear);
    for (auto& w : linear.transition) {
      for (double& v : w) v = normal(rng);
    }
    GenerativeParams planted = network;
    plant_linear_transitions(linear, &planted);
    EXPECT_EQ(planted.config.transition, type);
    for (int s = 0; s < config.num_states; ++s) {
      for (int trial = 0; trial < 5; ++trial) {
        Eigen::VectorXd z1(3), z2(3);
        for (int i = 0; i < 3; ++i) z1(i) = 3 * normal(rng), z2(i) = 3 * normal(rng);
        const double* lagged[2] = {z1.data(), z2.data()};
        Eigen::VectorXd mean_l(3), sd_l(3), mean_n(3), sd_n(3);
        transition_moments(linear.layout(), linear.transition[s].data(), lagged, mean_l.data(), sd_l.data());
        transition_moments(planted.layout(), planted.transition[s].data(), lagged, mean_n.data(), sd_n.data());
        EXPECT_LT((mean_l - mean_n).cwiseAbs().maxCoeff(), 1e-12) << to_string(type);
        EXPECT_LT((sd_l - sd_n).cwiseAbs().maxCoeff(), 1e-12) << to_string(type);
      }
    }
    const GenerativeParams back = linear_part_of(planted);
    for (int s = 0; s < config.num_states; ++s) {
      for (size_t i = 0; i < linear.transition[s].size(); ++i) {
        EXPECT_NEAR(back.transition[s][i], linear.transition[s][i], 1e-12) << to_string(type);
      }
    }
  }
}

// A fit with a pre-fit (either kind) reports its rounds numbered through the pre-fit, and
// resuming one of its checkpoints reproduces the uninterrupted fit.
TEST(Fit, PrefitRoundsAreCountedAndResumable) {
 for (Prefit prefit : {Prefit::kLinear, Prefit::kOneState}) {
  SCOPED_TRACE(to_string(prefit));
  FitOptions o = quick_fit();
  o.prefit = prefit;
  o.prefit_rounds = 4;
  o.max_rounds = o.min_rounds = 8;  // rounds after the pre-fit
  const Sequence data = short_pendulum(60);
  std::vector<int> seen;  // what a progress display or the restarts' screening is told
  FitOptions watched = o;
  watched.on_round = [&](int round, const ElboTerms&, double) { seen.push_back(round); };
  const FitResult straight = fit_model({data}, ModelConfig(), watched);
  ASSERT_EQ(straight.report.rounds, 12);
  ASSERT_EQ(straight.report.history.size(), 12u);
  ASSERT_EQ(seen.size(), 12u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<int>(i) + 1);
  for (size_t i = 0; i < straight.report.history.size(); ++i) {
    EXPECT_EQ(straight.report.history[i].round, static_cast<int>(i) + 1);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "switchdyn_warmup_test.ckpt").string();
  FitOptions checkpointed = o;
  checkpointed.checkpoint_path = path;
  checkpointed.checkpoint_every = 5;
  fit_model({data}, ModelConfig(), checkpointed);
  const FitCheckpoint cp = load_checkpoint(path);
  EXPECT_EQ(cp.next_round, 11);  // the last checkpoint due, round 10 of the fit
  EXPECT_EQ(cp.history.size(), 10u);
  FitOptions resumed = o;
  resumed.resume_from = &cp;
  const FitResult again = fit_model({data}, ModelConfig(), resumed);
  std::remove(path.c_str());
  EXPECT_EQ(again.report.rounds, straight.report.rounds);
  EXPECT_EQ(again.model.params.transition, straight.model.params.transition);
  EXPECT_EQ(again.posteriors[0].mean, straight.posteriors[0].mean);
  if (prefit == Prefit::kOneState) {
    // The transition prior's centre travels in the checkpoint; one without it (format 1, a fit
    // from before the prior) resumes without the prior, as that fit ran: no other result.
    ASSERT_EQ(cp.transition_prior_centre.size(), straight.model.params.transition.front().size());
    FitCheckpoint old_format = cp;
    old_format.transition_prior_centre.clear();
    FitOptions resumed_old = o;
    resumed_old.resume_from = &old_format;
    const FitResult without = fit_model({data}, ModelConfig(), resumed_old);
    EXPECT_EQ(without.report.rounds, straight.report.rounds);
    EXPECT_NE(without.model.params.transition, straight.model.params.transition);
  }
 }
}

// Without a pre-fit length (--advanced prefit-rounds) each pre-fit runs its own default number of rounds (the linear one
// fewer: docs/results.md), an explicit count overrides it, and the model file records the count
// used.
TEST(Fit, EachPrefitRunsItsOwnDefaultNumberOfRounds) {
  const Sequence data = short_pendulum(60);
  for (Prefit prefit : {Prefit::kLinear, Prefit::kOneState}) {
    SCOPED_TRACE(to_string(prefit));
    FitOptions o = quick_fit();
    o.prefit = prefit;
    o.max_rounds = o.min_rounds = 3;  // rounds after the pre-fit
    const int expected = prefit == Prefit::kLinear ? 8 : 15;
    EXPECT_EQ(o.prefit_rounds_used(), expected);
    EXPECT_EQ(fit_model({data}, ModelConfig(), o).report.rounds, expected + 3);
    EXPECT_NE(o.describe().find("prefit_rounds=" + std::to_string(expected)), std::string::npos);
    o.prefit_rounds = 2;
    EXPECT_EQ(fit_model({data}, ModelConfig(), o).report.rounds, 2 + 3);
  }
}

// The report's solver times count every solve of both phases: each round and each phase's
// final polish solve every sequence's q(z) once; the generative solves run once per round.
TEST(Fit, SolverTimesCountEverySolveOfBothPhases) {
  const Sequence a = short_pendulum(60, 1), b = short_pendulum(50, 2);
  FitOptions o = quick_fit();
  o.prefit_rounds = 2;
  o.max_rounds = o.min_rounds = 3;
  const FitReport report = fit_model({a, b}, ModelConfig(), o).report;
  ASSERT_EQ(report.rounds, 2 + 3);
  const SolverTimes& times = report.solver_times;
  EXPECT_EQ(times.variational.solves, 2 * ((2 + 1) + (3 + 1)));
  EXPECT_GE(times.generative.solves, report.rounds);
  EXPECT_EQ(times.joint.solves, 0);
  for (const SolveTimes* t : {&times.variational, &times.generative}) {
    EXPECT_GE(t->iterations, t->solves);
    EXPECT_GT(t->total, 0.0);
    EXPECT_GT(t->linear_solver, 0.0);
    EXPECT_LE(t->linear_solver + t->jacobian_evaluation + t->residual_evaluation, t->total);
  }
}

// The one-state pre-fit's model: the regression of every frame's latent on its lags (so its
// one-step squared error over all frames is no larger than any state's own regression's), the
// posteriors' q(s) that one state; and the way back copies it into every state.
TEST(Fit, OneStatePrefitFitsEveryFrameAndSpreadsToEveryState) {
  const Sequence data = short_pendulum(120);
  ModelConfig config;
  config.transition = TransitionType::kLinear;
  GenerativeParams params = GenerativeParams::zeros(config, data.num_channels());
  std::vector<VariationalParams> posteriors;
  std::mt19937_64 rng(1);
  const RowMatrix x = data.values;
  initialize_model({&x}, InitializationOptions(), &rng, &params, &posteriors);
  const GenerativeParams single = one_state_part_of(params, &posteriors);
  ASSERT_EQ(single.config.num_states, 1);
  ASSERT_EQ(posteriors[0].state_prob.cols(), 1);
  EXPECT_EQ(single.emission, params.emission);
  const RowMatrix& m = posteriors[0].mean;
  auto squared_error = [&](const GenerativeParams& p, int state) {
    double sum = 0.0;
    for (int t = 2; t < m.rows(); ++t) {
      Eigen::VectorXd z1 = m.row(t - 1).transpose(), z2 = m.row(t - 2).transpose(), mean(2), log_sd(2);
      const double* lagged[2] = {z1.data(), z2.data()};
      transition_moments(p.layout(), p.transition[state].data(), lagged, mean.data(), log_sd.data());
      sum += (m.row(t).transpose() - mean).squaredNorm();
    }
    return sum;
  };
  const double pooled = squared_error(single, 0);
  for (int s = 0; s < 2; ++s) EXPECT_LE(pooled, squared_error(params, s) * (1 + 1e-9)) << "state " << s;
  EXPECT_LT(pooled, std::max(squared_error(params, 0), squared_error(params, 1)));
  spread_one_state(single, &params);
  for (int s = 0; s < 2; ++s) EXPECT_EQ(params.transition[s], single.transition[0]);
  EXPECT_EQ(params.config.num_states, 2);
}

// fit_model assigns the state layer's states after the one-state pre-fit (the layer being fitted
// beside it): the same fit as assigning them before, only while the pre-fit reads neither the
// states nor the per-state transitions planted from them.
TEST(Fit, OneStatePrefitReadsNeitherTheStatesNorTheTransitionsPlantedFromThem) {
  const Sequence data = short_pendulum(120);
  const RowMatrix x = data.values;
  ModelConfig config;
  GenerativeParams params = GenerativeParams::zeros(config, data.num_channels());
  std::vector<VariationalParams> posteriors;
  std::mt19937_64 init_rng(1);
  initialize_model({&x}, InitializationOptions(), &init_rng, &params, &posteriors);
  // Another assignment (the two states swapped frame by frame), its transitions planted.
  GenerativeParams other_params = params;
  std::vector<VariationalParams> other = posteriors;
  const RowMatrix swapped = posteriors[0].state_prob.rowwise().reverse();
  initialize_from_states({swapped}, 0.9, &other_params, &other);
  ASSERT_NE(other_params.transition, params.transition);
  const RowMatrix other_states = other[0].state_prob;

  const FitOptions o;
  RoundSettings settings{2, 2, o.iterations_per_round, o.convergence_window, o.elbo_tolerance, o.kl_weight,
                         o.sampled_reconstruction, o.learn_initial_priors, true, o.strategy, 1, o.min_obs_sd, nullptr};
  settings.transition_frames = o.transition_frames;
  settings.state_posterior = o.state_posterior;
  const std::vector<RangeOfFrames> ranges = {{0, static_cast<int>(x.rows())}};
  std::mt19937_64 rng(2), other_rng(2);
  run_prefit(Prefit::kOneState, {&x}, ranges, settings, &rng, &params, &posteriors);
  run_prefit(Prefit::kOneState, {&x}, ranges, settings, &other_rng, &other_params, &other);
  EXPECT_EQ(params.transition, other_params.transition);
  EXPECT_EQ(params.emission, other_params.emission);
  EXPECT_EQ(params.obs_sd, other_params.obs_sd);
  EXPECT_EQ(posteriors[0].mean, other[0].mean);
  EXPECT_EQ(posteriors[0].log_sd, other[0].log_sd);
  EXPECT_EQ(other[0].state_prob, other_states);  // each keeps its assignment for the fit proper
}

}  // namespace
}  // namespace switchdyn
