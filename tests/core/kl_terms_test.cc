// The KL residuals against closed forms written out independently here.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <ceres/sized_cost_function.h>

#include "ceres_model/finite_cost.h"
#include "ceres_model/kl_terms.h"

namespace switchdyn {
namespace {

// KL(N(mq, sq^2) || N(mp, sp^2)) for one dimension, textbook form.
double textbook_gaussian_kl(double mq, double sq, double mp, double sp) {
  return std::log(sp / sq) + (sq * sq + (mq - mp) * (mq - mp)) / (2 * sp * sp) - 0.5;
}

TEST(GaussianKl, ResidualsHalfSquaredEqualWeightedClosedForm) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int k = 3;
    std::vector<double> m(k), ls(k), mu(k), lsp(k), r(2 * k);
    double expected = 0.0;
    for (int i = 0; i < k; ++i) {
      m[i] = normal(rng);
      mu[i] = normal(rng);
      // Include log-scale differences tiny enough to take the series branch.
      ls[i] = normal(rng);
      lsp[i] = trial % 4 == 0 ? ls[i] + 1e-5 * normal(rng) : normal(rng);
      expected += textbook_gaussian_kl(m[i], std::exp(ls[i]), mu[i], std::exp(lsp[i]));
    }
    const double weight = 0.3 + 0.01 * trial;
    gaussian_kl_residuals(k, m.data(), ls.data(), mu.data(), lsp.data(), weight, r.data());
    double half_sq = 0.0;
    for (double v : r) half_sq += 0.5 * v * v;
    EXPECT_NEAR(half_sq, weight * expected, 1e-10 * (1 + weight * expected));
    EXPECT_NEAR(gaussian_kl(k, m.data(), ls.data(), mu.data(), lsp.data()), expected, 1e-10 * (1 + expected));
  }
}

TEST(GaussianKl, IsZeroOnlyWhenDistributionsAgree) {
  const double m[2] = {0.4, -1.0}, ls[2] = {-0.3, 0.2};
  EXPECT_NEAR(gaussian_kl(2, m, ls, m, ls), 0.0, 1e-15);
  const double shifted[2] = {0.5, -1.0};
  EXPECT_GT(gaussian_kl(2, m, ls, shifted, ls), 0.0);
}

TEST(CategoricalKl, MatchesDirectSumWithSoftmax) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> normal(0.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const int s = 4;
    std::vector<double> logits(s), q(s);
    double z = 0.0, qz = 0.0;
    for (int i = 0; i < s; ++i) {
      logits[i] = normal(rng) + (trial % 10 == 0 ? 500.0 : 0.0);  // large logits: log-sum-exp must hold
      q[i] = std::exp(normal(rng));
      qz += q[i];
    }
    if (trial % 7 == 0) q[1] = 0.0;  // 0 log 0 = 0
    qz = 0.0;
    for (double v : q) qz += v;
    for (double& v : q) v /= qz;
    const double top = *std::max_element(logits.begin(), logits.end());
    for (double l : logits) z += std::exp(l - top);
    double expected = 0.0;
    for (int i = 0; i < s; ++i) {
      const double p = std::exp(logits[i] - top) / z;
      if (q[i] > 0) expected += q[i] * std::log(q[i] / p);
    }
    EXPECT_NEAR(categorical_kl(s, q.data(), logits.data()), expected, 1e-9);
    EXPECT_GE(categorical_kl(s, q.data(), logits.data()), -1e-12);
  }
}

// r = exp(x), dr/dx = exp(x): overflows for large x, as a posterior sd's exp does.
class ExpCost : public ceres::SizedCostFunction<1, 1> {
 public:
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    r[0] = std::exp(p[0][0]);
    if (j && j[0]) j[0][0] = r[0];
    return true;
  }
};

TEST(RejectNonFinite, PassesFiniteEvaluationsAndFailsInfiniteOnes) {
  RejectNonFinite cost(new ExpCost);
  EXPECT_EQ(cost.num_residuals(), 1);
  ASSERT_EQ(cost.parameter_block_sizes().size(), 1u);
  double x = 1.0, r = 0.0, jac = 0.0;
  const double* parameters[] = {&x};
  double* jacobians[] = {&jac};
  ASSERT_TRUE(cost.Evaluate(parameters, &r, jacobians));
  EXPECT_DOUBLE_EQ(r, std::exp(1.0));
  EXPECT_DOUBLE_EQ(jac, std::exp(1.0));
  x = 1000.0;  // exp overflows
  EXPECT_FALSE(cost.Evaluate(parameters, &r, jacobians));
  EXPECT_FALSE(cost.Evaluate(parameters, &r, nullptr));
}

}  // namespace
}  // namespace switchdyn
