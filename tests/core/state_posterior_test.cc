// q(s) of eq. 7 against a brute-force computation written out here with Eigen matrices.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "ceres_model/transition.h"
#include "datasets/errors.h"
#include "solvers/variational/elbo.h"
#include "solvers/variational/state_posterior.h"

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

// The chain posterior against enumerating every state path. At t = 0: p(path) ∝ softmax(pi)(s_0)
// phi_0(s_0) prod_{0 < t < end} P_t(s_{t-1}, s_t) phi_t(s_t). With frames before `first` held,
// the path is conditioned on s_{first-1} (whose q stays as it is) and mixed over that q:
// q(path) = sum_{s'} q(s_{first-1} = s') p(path | s').
struct PathPosterior {
  RowMatrix marginal;                 // frames x S
  std::vector<Eigen::MatrixXd> given;  // per frame: row s' = q(s_t | s_{t-1} = s')
};

PathPosterior enumerate_paths(const GenerativeParams& p, const RowMatrix& z, const VariationalParams& q, int first, int end) {
  const int s = p.config.num_states, frames = end - first;
  auto phi = [&](int t, int state) {
    if (t < p.config.max_lag()) return 1.0;
    std::vector<const double*> lagged;
    for (int lag : p.config.lags) lagged.push_back(z.row(t - lag).data());
    return std::exp(expected_transition_log_density(p, state, q.mean.row(t).data(), q.log_sd.row(t).data(), lagged.data()));
  };
  int paths = 1;
  for (int i = 0; i < frames + 1; ++i) paths *= s;  // path[0] is s_{first-1} (a dummy 0 at first = 0)
  auto decode = [&](int code, std::vector<int>* path) {
    for (int i = 0; i <= frames; ++i, code /= s) (*path)[i] = code % s;
  };
  // Unnormalised weight of a path given its start.
  auto weight = [&](const std::vector<int>& path) {
    double w = first == 0 ? softmax(Eigen::Map<const Vector>(p.initial_state_logits.data(), s))(path[1]) * phi(0, path[1])
                          : switch_probabilities(p, z.row(first - 1).data())(path[0], path[1]) * phi(first, path[1]);
    for (int t = first + 1; t < end; ++t) {
      w *= switch_probabilities(p, z.row(t - 1).data())(path[t - first], path[t - first + 1]) * phi(t, path[t - first + 1]);
    }
    return w;
  };
  std::vector<int> path(frames + 1);
  Vector per_start = Vector::Zero(s);
  for (int code = 0; code < paths; ++code) {
    decode(code, &path);
    if (first > 0 || path[0] == 0) per_start(path[0]) += weight(path);
  }
  PathPosterior out;
  out.marginal = RowMatrix::Zero(end, s);
  std::vector<Eigen::MatrixXd> pair(end, Eigen::MatrixXd::Zero(s, s));  // of (s_{t-1}, s_t); at `first`, given s_{first-1}
  for (int code = 0; code < paths; ++code) {
    decode(code, &path);
    if (first == 0 && path[0] != 0) continue;
    const double given_start = weight(path) / per_start(path[0]);
    const double w = first == 0 ? given_start : q.state_prob(first - 1, path[0]) * given_start;
    for (int t = first; t < end; ++t) {
      out.marginal(t, path[t - first + 1]) += w;
      if (t > 0) pair[t](path[t - first], path[t - first + 1]) += t == first ? given_start : w;
    }
  }
  out.given.resize(end);
  for (int t = std::max(first, 1); t < end; ++t) {
    out.given[t] = pair[t];
    for (int from = 0; from < s; ++from) out.given[t].row(from) /= pair[t].row(from).sum();
  }
  return out;
}

TEST_P(StatePosteriorTest, ChainEqualsEnumeratedPaths) {
  std::mt19937_64 rng(8);
  const GenerativeParams p = random_model(std::get<0>(GetParam()), std::get<1>(GetParam()), rng);
  const int frames = 7, k = 2, s = 3;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int first : {0, 3}) {
    VariationalParams q;
    q.mean = RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); });
    q.log_sd = RowMatrix::Constant(frames, k, -1.0);
    q.state_prob = RowMatrix::Constant(frames, s, 0.0);
    q.state_prob.col(1).setConstant(0.7);  // the held frames' q(s), uneven
    q.state_prob.col(2).setConstant(0.3);
    const RowMatrix z = sample_latents(q, RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); }));
    const int end = frames - 1;  // the last frame is left out: nothing may read it
    update_state_chain(p, z, &q, first, end);
    const PathPosterior expected = enumerate_paths(p, z, q, first, end);
    ASSERT_EQ(q.state_transition.rows(), frames);
    ASSERT_EQ(q.state_transition.cols(), s * s);
    for (int t = first; t < end; ++t) {
      for (int state = 0; state < s; ++state) {
        EXPECT_NEAR(q.state_prob(t, state), expected.marginal(t, state), 1e-9) << "first " << first << " t " << t;
        for (int from = 0; from < s && t > 0; ++from) {
          EXPECT_NEAR(q.state_given_previous(t, from)[state], expected.given[t](from, state), 1e-9)
              << "first " << first << " t " << t << " from " << from;
        }
      }
    }
    // Frames outside [first, end) are not touched.
    EXPECT_DOUBLE_EQ(q.state_prob(end, 1), 0.7);
    if (first > 0) EXPECT_DOUBLE_EQ(q.state_prob(first - 1, 2), 0.3);
  }
}

// The chain is the ELBO's optimum over state-path distributions for fixed q(z), noise and
// model, so it is at least as good as eq. 7's independent frames (one such distribution).
TEST_P(StatePosteriorTest, ChainElboAtLeastFilteredElbo) {
  std::mt19937_64 rng(13);
  const GenerativeParams p = random_model(std::get<0>(GetParam()), std::get<1>(GetParam()), rng);
  const int frames = 30, k = 2, s = 3;
  std::normal_distribution<double> normal(0.0, 1.0);
  VariationalParams q;
  q.mean = RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); });
  q.log_sd = RowMatrix::Constant(frames, k, -1.0);
  q.state_prob = RowMatrix::Constant(frames, s, 1.0 / s);
  const RowMatrix x = RowMatrix::NullaryExpr(frames, 4, [&]() { return normal(rng); });
  const RowMatrix z = sample_latents(q, RowMatrix::NullaryExpr(frames, k, [&]() { return normal(rng); }));
  VariationalParams filtered = q, chain = q;
  update_state_posteriors(p, z, &filtered);
  update_state_chain(p, z, &chain);
  const double elbo_filtered = evaluate_elbo(p, x, filtered, z, 0, frames).elbo();
  const double elbo_chain = evaluate_elbo(p, x, chain, z, 0, frames).elbo();
  EXPECT_GT(elbo_chain, elbo_filtered + 1e-6);
  // And better than a chain whose transitions are nudged away from the optimum.
  VariationalParams nudged = chain;
  for (int t = 1; t < frames; ++t) {
    for (int from = 0; from < s; ++from) {
      auto row = nudged.state_transition.row(t).segment(from * s, s);
      row = 0.9 * row + Eigen::RowVectorXd::Constant(s, 0.1 / s);
    }
    nudged.state_prob.row(t) = Eigen::RowVectorXd::Zero(s);
    for (int from = 0; from < s; ++from) {
      nudged.state_prob.row(t) += nudged.state_prob(t - 1, from) * nudged.state_transition.row(t).segment(from * s, s);
    }
  }
  EXPECT_GT(elbo_chain, evaluate_elbo(p, x, nudged, z, 0, frames).elbo());
}

// Parsing, with the error naming the option.
TEST(StatePosteriorFamily, ParsesAndRejects) {
  EXPECT_EQ(parse_state_posterior("chain"), StatePosterior::kChain);
  EXPECT_EQ(parse_state_posterior("filtered"), StatePosterior::kFiltered);
  EXPECT_EQ(to_string(StatePosterior::kChain), "chain");
  try {
    parse_state_posterior("smoothed");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--state-posterior"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, StatePosteriorTest,
                         ::testing::Combine(::testing::Values(TransitionType::kMlp, TransitionType::kGated, TransitionType::kLinear),
                                            ::testing::Values(SwitchType::kRecurrent, SwitchType::kNonRecurrent)));

}  // namespace
}  // namespace switchdyn
