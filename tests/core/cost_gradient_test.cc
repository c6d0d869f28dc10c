// Every cost functor's Jacobian against numerical differentiation (ceres::GradientChecker).

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "ceres_model/categorical_kl_cost.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/reconstruction_cost.h"

namespace switchdyn {
namespace {

std::vector<double> random_vector(int n, std::mt19937_64& rng, double scale = 0.5) {
  std::normal_distribution<double> normal(0.0, scale);
  std::vector<double> v(n);
  for (double& x : v) x = normal(rng);
  return v;
}

// Central differences over every parameter of every block against the cost's own Jacobian.
void expect_gradients_match(const ceres::CostFunction& cost, std::vector<std::vector<double>>& blocks) {
  const int rows = cost.num_residuals();
  std::vector<const double*> pointers;
  std::vector<std::vector<double>> jacobians;
  std::vector<double*> jacobian_pointers;
  for (auto& b : blocks) {
    pointers.push_back(b.data());
    jacobians.emplace_back(rows * b.size());
  }
  for (auto& j : jacobians) jacobian_pointers.push_back(j.data());
  std::vector<double> residuals(rows), plus(rows), minus(rows);
  ASSERT_TRUE(cost.Evaluate(pointers.data(), residuals.data(), jacobian_pointers.data()));
  constexpr double kStep = 1e-6;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int cols = static_cast<int>(blocks[b].size());
    for (int c = 0; c < cols; ++c) {
      const double saved = blocks[b][c];
      blocks[b][c] = saved + kStep;
      ASSERT_TRUE(cost.Evaluate(pointers.data(), plus.data(), nullptr));
      blocks[b][c] = saved - kStep;
      ASSERT_TRUE(cost.Evaluate(pointers.data(), minus.data(), nullptr));
      blocks[b][c] = saved;
      for (int r = 0; r < rows; ++r) {
        const double numeric = (plus[r] - minus[r]) / (2 * kStep);
        const double analytic = jacobians[b][r * cols + c];
        EXPECT_NEAR(analytic, numeric, 1e-6 + 1e-5 * std::abs(numeric)) << "block " << b << " row " << r << " col " << c;
      }
    }
  }
}

TEST(ReconstructionCost, AnalyticExpectationJacobianMatchesNumeric) {
  std::mt19937_64 rng(1);
  const int n = 3, k = 4;
  const std::vector<double> x = {0.3, std::nan(""), -1.2};
  const double sd = 0.7;
  ReconstructionCost cost(x.data(), n, k, nullptr, &sd);
  std::vector<std::vector<double>> blocks = {random_vector(n * k + n, rng), random_vector(k, rng), random_vector(k, rng)};
  expect_gradients_match(cost, blocks);
}

TEST(ReconstructionCost, SampledJacobianMatchesNumeric) {
  std::mt19937_64 rng(2);
  const int n = 2, k = 3;
  const std::vector<double> x = {0.3, -0.4};
  const std::vector<double> noise = random_vector(k, rng, 1.0);
  const double sd = 0.2;
  ReconstructionCost cost(x.data(), n, k, noise.data(), &sd);
  std::vector<std::vector<double>> blocks = {random_vector(n * k + n, rng), random_vector(k, rng), random_vector(k, rng)};
  expect_gradients_match(cost, blocks);
}

class TransitionKlCostTest : public ::testing::TestWithParam<TransitionType> {};

TEST_P(TransitionKlCostTest, JacobianMatchesNumeric) {
  std::mt19937_64 rng(7);
  const int k = 3;
  const TransitionLayout layout(GetParam(), k, 2);
  const std::vector<double> noise1 = random_vector(k, rng, 1.0), noise2 = random_vector(k, rng, 1.0);
  const double weight = 0.6;
  std::unique_ptr<ceres::CostFunction> cost(TransitionKlCost::Create(layout, {noise1.data(), noise2.data()}, &weight, 0.5));
  std::vector<std::vector<double>> blocks;
  for (int i = 0; i < 6; ++i) blocks.push_back(random_vector(k, rng));
  blocks.push_back(random_vector(layout.size(), rng));
  expect_gradients_match(*cost, blocks);
}

INSTANTIATE_TEST_SUITE_P(AllTransitionTypes, TransitionKlCostTest,
                         ::testing::Values(TransitionType::kMlp, TransitionType::kGated, TransitionType::kLinear));

TEST(InitialLatentKlCost, JacobianMatchesNumeric) {
  std::mt19937_64 rng(4);
  const int k = 2;
  std::unique_ptr<ceres::CostFunction> cost(InitialLatentKlCost::Create(k, 1.0));
  std::vector<std::vector<double>> blocks = {random_vector(k, rng), random_vector(k, rng), random_vector(2 * k, rng)};
  expect_gradients_match(*cost, blocks);
}

TEST(RecurrentStateKlCost, JacobianMatchesNumeric) {
  std::mt19937_64 rng(5);
  const int s = 3, k = 2;
  const std::vector<double> noise = random_vector(k, rng, 1.0);
  const std::vector<double> q = {0.2, 0.5, 0.3};
  const double weight = 0.8;
  std::unique_ptr<ceres::CostFunction> cost(RecurrentStateKlCost::Create(s, k, noise.data(), q.data(), &weight, 1.0));
  std::vector<std::vector<double>> blocks = {random_vector(k, rng), random_vector(k, rng), random_vector(s * k, rng),
                                             random_vector(s, rng)};
  expect_gradients_match(*cost, blocks);
}

TEST(StateKlCost, JacobianMatchesNumeric) {
  std::mt19937_64 rng(6);
  const std::vector<double> q = {0.7, 0.3};
  std::unique_ptr<ceres::CostFunction> cost(StateKlCost::Create(2, q.data(), nullptr, 1.0));
  std::vector<std::vector<double>> blocks = {random_vector(2, rng)};
  expect_gradients_match(*cost, blocks);
}

}  // namespace
}  // namespace switchdyn
