// q(s) of eq. 7 against a brute-force computation written out here with Eigen matrices.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "solvers/state_posterior.h"

namespace switchdyn {
namespace {

GenerativeParams random_model(TransitionType type, SwitchType switching, std::mt19937_64& rng) {
  ModelConfig c;
  c.num_states = 3;
  c.latent_dim = 2;
  c.lags = {1, 3};
  c.transition = type;
  c.switching = switching;
  GenerativeParams p = GenerativeParams::zeros(c, 4);
  std::normal_distribution<double> normal(0.0, 0.5);
  auto fill = [&](std::vector<double>& v) {
    for (double& x : v) x = normal(rng);
  };
  for (auto& v : p.transition) fill(v);
  for (auto& v : p.switch_weights) fill(v);
  for (auto& v : p.switch_bias) fill(v);
  fill(p.initial_state_logits);
  return p;
}

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

Matrix square(const std::vector<double>& w, int at, int k) {
  return Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(w.data() + at, k, k);
}
Vector vec(const std::vector<double>& w, int at, int k) { return Eigen::Map<const Vector>(w.data() + at, k); }
Vector prelu(const Vector& x, double slope) { return x.unaryExpr([slope](double v) { return v > 0 ? v : slope * v; }); }

// Table 1 MLP, written with Eigen from the layout.
void brute_force_moments(const GenerativeParams& p, int s, const std::vector<Vector>& lagged, Vector* mean, Vector* log_sd) {
  const TransitionLayout l = p.layout();
  const auto& w = p.transition[s];
  const int k = l.latent_dim();
  if (l.type() == TransitionType::kLinear) {
    *mean = vec(w, l.linear_bias(), k);
    for (int j = 0; j < l.num_lags(); ++j) *mean += square(w, l.linear(j), k) * lagged[j];
    *log_sd = vec(w, l.log_sd_head(), k);
  } else {
    Vector hidden = Vector::Zero(k);
    for (int j = 0; j < l.num_lags(); ++j) {
      hidden += prelu(square(w, l.lag_hidden(j), k) * lagged[j] + vec(w, l.lag_hidden(j) + k * k, k), w[l.hidden_slope()]);
    }
    *mean = square(w, l.output(), k) * hidden + vec(w, l.output() + k * k, k);
    if (l.type() == TransitionType::kGated) {
      Vector linear = vec(w, l.linear_bias(), k);
      for (int j = 0; j < l.num_lags(); ++j) linear += square(w, l.linear(j), k) * lagged[j];
      const Vector g = (-(square(w, l.gate(), k) * hidden + vec(w, l.gate() + k * k, k))).array().exp().matrix();
      const Vector gate = (1.0 / (1.0 + g.array())).matrix();
      *mean = ((1.0 - gate.array()) * linear.array() + gate.array() * mean->array()).matrix();
    }
    *log_sd = square(w, l.log_sd_head(), k) * prelu(*mean, w[l.head_slope()]) + vec(w, l.log_sd_head() + k * k, k);
  }
  *log_sd = log_sd->unaryExpr([](double v) { return kLogSdLimit * std::tanh(v / kLogSdLimit); });
}

Vector softmax(const Vector& logits) {
  const Vector e = (logits.array() - logits.maxCoeff()).exp();
  return e / e.sum();
}

class StatePosteriorTest : public ::testing::TestWithParam<std::tuple<TransitionType, SwitchType>> {};

TEST_P(StatePosteriorTest, NormalisedAndEqualToBruteForce) {
  std::mt19937_64 rng(21);
  const GenerativeParams p = random_model(std::get<0>(GetParam()), std::get<1>(GetParam()), rng);
  const int frames = 12, k = 2, s = 3;
  VariationalParams q;
  std::normal_distribution<double> normal(0.0, 1.0);
  q.mean = RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); });
  q.log_sd = RowMatrix::Constant(frames, k, -1.0);
  q.state_prob = RowMatrix::Constant(frames, s, 1.0 / s);
  const RowMatrix noise = RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); });
  const RowMatrix z = sample_latents(q, noise);
  update_state_posteriors(p, z, &q);

  Vector previous;
  for (int t = 0; t < frames; ++t) {
    EXPECT_NEAR(q.state_prob.row(t).sum(), 1.0, 1e-12);
    Vector unnormalised(s);
    for (int state = 0; state < s; ++state) {
      double prior;
      if (t == 0) {
        prior = softmax(Eigen::Map<const Vector>(p.initial_state_logits.data(), s))(state);
      } else {
        prior = 0.0;
        for (int from = 0; from < s; ++from) {
          Vector logits = Eigen::Map<const Vector>(p.switch_bias[from].data(), s);
          if (p.config.switching == SwitchType::kRecurrent) {
            logits += Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(p.switch_weights[from].data(), s, k) *
                      z.row(t - 1).transpose();
          }
          prior += previous(from) * softmax(logits)(state);
        }
      }
      double likelihood = 1.0;
      if (t >= 3) {
        Vector mean, log_sd;
        brute_force_moments(p, state, {z.row(t - 1).transpose(), z.row(t - 3).transpose()}, &mean, &log_sd);
        likelihood = 1.0;
        for (int i = 0; i < k; ++i) {
          // The expectation over q(z_t) of the log density: that of the mean less half the
          // ratio of q's variance to the transition's.
          const double sd = std::exp(log_sd(i));
          const double variance_ratio = std::exp(2 * q.log_sd(t, i)) / (sd * sd);
          likelihood *= std::exp(-0.5 * std::pow((q.mean(t, i) - mean(i)) / sd, 2) - 0.5 * variance_ratio) /
                        (std::sqrt(2 * M_PI) * sd);
        }
      }
      unnormalised(state) = prior * likelihood;
    }
    const Vector expected = unnormalised / unnormalised.sum();
    for (int state = 0; state < s; ++state) EXPECT_NEAR(q.state_prob(t, state), expected(state), 1e-9) << "t=" << t;
    previous = q.state_prob.row(t).transpose();
  }
}

// The closed-form expectation against a Monte-Carlo average of the density at samples of q(z_t).
TEST(ExpectedTransitionLogDensity, MatchesMonteCarloAverage) {
  std::mt19937_64 rng(5);
  const GenerativeParams p = random_model(TransitionType::kGated, SwitchType::kRecurrent, rng);
  const double mean_z[2] = {0.3, -0.7}, log_sd_z[2] = {-0.4, -1.2};
  const double lag1[2] = {0.1, 0.2}, lag3[2] = {-0.5, 0.4};
  const double* lagged[2] = {lag1, lag3};
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int state = 0; state < 3; ++state) {
    double sum = 0.0;
    const int draws = 200000;
    for (int i = 0; i < draws; ++i) {
      const double z[2] = {mean_z[0] + std::exp(log_sd_z[0]) * normal(rng), mean_z[1] + std::exp(log_sd_z[1]) * normal(rng)};
      sum += transition_log_density(p, state, z, lagged);
    }
    const double closed_form = expected_transition_log_density(p, state, mean_z, log_sd_z, lagged);
    EXPECT_NEAR(closed_form, sum / draws, 0.02 * (1.0 + std::abs(closed_form))) << "state " << state;
    // Without the variance, the density at the mean: larger by half the variance ratios.
    EXPECT_GT(expected_transition_log_density(p, state, mean_z, nullptr, lagged), closed_form);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, StatePosteriorTest,
                         ::testing::Combine(::testing::Values(TransitionType::kMlp, TransitionType::kGated, TransitionType::kLinear),
                                            ::testing::Values(SwitchType::kRecurrent, SwitchType::kNonRecurrent)));

}  // namespace
}  // namespace switchdyn
