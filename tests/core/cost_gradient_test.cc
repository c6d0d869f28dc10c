// Every cost functor's Jacobian against numerical differentiation (ceres::GradientChecker).

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "ceres_model/categorical_kl_cost.h"
#include "ceres_model/factored_weight_jacobian.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/held_blocks_cost.h"
#include "ceres_model/reconstruction_cost.h"
#include "ceres_model/stacked_cost.h"
#include "ceres_model/transition.h"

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

// Two implementations of the same cost agree in residuals and every Jacobian entry.
void expect_same_evaluation(const ceres::CostFunction& a, const ceres::CostFunction& b,
                            std::vector<std::vector<double>>& blocks) {
  const int rows = a.num_residuals();
  ASSERT_EQ(rows, b.num_residuals());
  std::vector<const double*> pointers;
  std::vector<std::vector<double>> ja, jb;
  std::vector<double*> pa, pb;
  for (auto& block : blocks) {
    pointers.push_back(block.data());
    ja.emplace_back(rows * block.size());
    jb.emplace_back(rows * block.size());
  }
  for (size_t i = 0; i < blocks.size(); ++i) {
    pa.push_back(ja[i].data());
    pb.push_back(jb[i].data());
  }
  std::vector<double> ra(rows), rb(rows);
  ASSERT_TRUE(a.Evaluate(pointers.data(), ra.data(), pa.data()));
  ASSERT_TRUE(b.Evaluate(pointers.data(), rb.data(), pb.data()));
  for (int r = 0; r < rows; ++r) EXPECT_NEAR(ra[r], rb[r], 1e-12 * (1 + std::abs(rb[r])));
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t e = 0; e < ja[i].size(); ++e) {
      EXPECT_NEAR(ja[i][e], jb[i][e], 1e-10 * (1 + std::abs(jb[i][e]))) << "block " << i << " entry " << e;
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
  std::vector<std::vector<double>> blocks;
  for (int i = 0; i < 6; ++i) blocks.push_back(random_vector(k, rng));
  blocks.push_back(random_vector(layout.size(), rng));
  TransitionKlCost analytic(layout, {noise1.data(), noise2.data()}, &weight, 0.5);
  expect_gradients_match(analytic, blocks);
  std::unique_ptr<ceres::CostFunction> autodiff(
      TransitionKlAutodiff::Create(layout, {noise1.data(), noise2.data()}, &weight, 0.5));
  expect_gradients_match(*autodiff, blocks);
  expect_same_evaluation(analytic, *autodiff, blocks);
}

TEST_P(TransitionKlCostTest, AnalyticMatchesAutodiffNearTheKlMinimum) {
  // Own log sd equal to the transition's: the signed-root residual sits at its series branch.
  std::mt19937_64 rng(8);
  const int k = 2;
  const TransitionLayout layout(GetParam(), k, 1);
  const std::vector<double> noise = random_vector(k, rng, 1.0);
  const double weight = 1.0;
  std::vector<std::vector<double>> blocks = {random_vector(k, rng), random_vector(k, rng), random_vector(k, rng),
                                             random_vector(k, rng), random_vector(layout.size(), rng)};
  std::vector<double> mean(k), log_sd(k);
  std::vector<double> sample(k);
  for (int i = 0; i < k; ++i) sample[i] = blocks[2][i] + std::exp(blocks[3][i]) * noise[i];
  const double* lagged[] = {sample.data()};
  transition_moments(layout, blocks[4].data(), lagged, mean.data(), log_sd.data());
  for (int i = 0; i < k; ++i) blocks[1][i] = log_sd[i] + 1e-6 * (i + 1);
  TransitionKlCost analytic(layout, {noise.data()}, &weight, 1.0);
  std::unique_ptr<ceres::CostFunction> autodiff(TransitionKlAutodiff::Create(layout, {noise.data()}, &weight, 1.0));
  expect_same_evaluation(analytic, *autodiff, blocks);
}

// Below its negligible weight the term is zero, residuals and every Jacobian (what the banded
// variational solves then leave out); at or above it, the same as without one.
TEST_P(TransitionKlCostTest, IsZeroBelowItsNegligibleWeight) {
  std::mt19937_64 rng(9);
  const int k = 3;
  const TransitionLayout layout(GetParam(), k, 2);
  const std::vector<double> noise1 = random_vector(k, rng, 1.0), noise2 = random_vector(k, rng, 1.0);
  std::vector<std::vector<double>> blocks;
  for (int i = 0; i < 6; ++i) blocks.push_back(random_vector(k, rng));
  blocks.push_back(random_vector(layout.size(), rng));
  double weight = 2e-6;
  const TransitionKlCost plain(layout, {noise1.data(), noise2.data()}, &weight, 0.5);
  const TransitionKlCost skipping(layout, {noise1.data(), noise2.data()}, &weight, 0.5, 1e-6);
  expect_same_evaluation(skipping, plain, blocks);
  weight = 5e-7;
  std::vector<const double*> pointers;
  std::vector<std::vector<double>> jacobians;
  std::vector<double*> jacobian_pointers;
  for (auto& block : blocks) {
    pointers.push_back(block.data());
    jacobians.emplace_back(skipping.num_residuals() * block.size(), 1.0);
  }
  for (auto& j : jacobians) jacobian_pointers.push_back(j.data());
  std::vector<double> residuals(skipping.num_residuals(), 1.0);
  ASSERT_TRUE(skipping.Evaluate(pointers.data(), residuals.data(), jacobian_pointers.data()));
  for (double r : residuals) EXPECT_EQ(r, 0.0);
  for (const auto& j : jacobians) {
    for (double v : j) EXPECT_EQ(v, 0.0);
  }
  std::vector<double> plain_residuals(plain.num_residuals());
  ASSERT_TRUE(plain.Evaluate(pointers.data(), plain_residuals.data(), nullptr));
  EXPECT_GT(std::abs(plain_residuals[0]), 0.0);
}

// The factored weight Jacobian that the transition-weight solves multiply by is the cost's own
// weight Jacobian, and its products and column norms are those of that matrix; K = 10 with
// two lags (the salsa fits' shape) and K = 3 with three.
TEST_P(TransitionKlCostTest, FactoredWeightJacobianIsTheWeightJacobian) {
  std::mt19937_64 rng(9);
  for (const auto& [k, lags] : {std::pair<int, int>{10, 2}, {3, 3}}) {
    const TransitionLayout layout(GetParam(), k, lags);
    std::vector<std::vector<double>> noise;
    for (int j = 0; j < lags; ++j) noise.push_back(random_vector(k, rng, 1.0));
    std::vector<const double*> noise_pointers;
    for (const auto& n : noise) noise_pointers.push_back(n.data());
    const double weight = 0.7;
    std::vector<std::vector<double>> blocks;
    for (int i = 0; i < 2 + 2 * lags; ++i) blocks.push_back(random_vector(k, rng));
    blocks.push_back(random_vector(layout.size(), rng));
    std::vector<const double*> pointers;
    for (const auto& b : blocks) pointers.push_back(b.data());
    const TransitionKlCost cost(layout, noise_pointers, &weight, 0.5);
    const int rows = cost.num_residuals(), p = layout.size();
    std::vector<double> residuals(rows), factored_residuals(rows), weight_jacobian(rows * p);
    std::vector<double*> jacobians(blocks.size(), nullptr);
    jacobians.back() = weight_jacobian.data();
    ASSERT_TRUE(cost.Evaluate(pointers.data(), residuals.data(), jacobians.data()));
    FactoredWeightJacobian factored;
    ASSERT_TRUE(cost.EvaluateWithFactoredWeights(pointers.data(), factored_residuals.data(), &factored));
    for (int r = 0; r < rows; ++r) EXPECT_NEAR(factored_residuals[r], residuals[r], 1e-12 * (1 + std::abs(residuals[r])));
    const Eigen::MatrixXd expected =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(weight_jacobian.data(), rows, p);
    const Eigen::MatrixXd dense = factored.dense();
    ASSERT_EQ(dense.rows(), rows);
    ASSERT_EQ(dense.cols(), p);
    EXPECT_LT((dense - expected).cwiseAbs().maxCoeff(), 1e-10 * (1 + expected.cwiseAbs().maxCoeff())) << "k " << k;
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(random_vector(p, rng).data(), p);
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(random_vector(rows, rng).data(), rows);
    Eigen::VectorXd jv = Eigen::VectorXd::Zero(rows), jty = Eigen::VectorXd::Zero(p), norms = Eigen::VectorXd::Zero(p);
    factored.multiply(v.data(), jv.data());
    factored.multiply_transpose(y.data(), jty.data());
    factored.add_squared_column_norms(norms.data());
    EXPECT_LT((jv - expected * v).norm(), 1e-10 * (1 + jv.norm()));
    EXPECT_LT((jty - expected.transpose() * y).norm(), 1e-10 * (1 + jty.norm()));
    EXPECT_LT((norms - expected.colwise().squaredNorm().transpose()).norm(), 1e-10 * (1 + norms.norm()));
  }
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

TEST(RecurrentStateKlCost, MatchesItsAutodiffReference) {
  std::mt19937_64 rng(7);
  for (const auto& [s, k] : {std::pair<int, int>{2, 2}, {4, 5}}) {
    const std::vector<double> noise = random_vector(k, rng, 1.0);
    std::vector<double> q(s, 0.0);
    q[0] = 0.6;
    q[s - 1] = 0.4;  // with S = 4, two states without mass (0 log 0 = 0)
    const double weight = 0.3;
    std::unique_ptr<ceres::CostFunction> analytic(RecurrentStateKlCost::Create(s, k, noise.data(), q.data(), &weight, 0.5));
    std::unique_ptr<ceres::CostFunction> autodiff(
        RecurrentStateKlAutodiff::Create(s, k, noise.data(), q.data(), &weight, 0.5));
    std::vector<std::vector<double>> blocks = {random_vector(k, rng), random_vector(k, rng),
                                               random_vector(s * k, rng, 1.5), random_vector(s, rng, 2.0)};
    expect_same_evaluation(*analytic, *autodiff, blocks);
  }
}

TEST(StateKlCost, JacobianMatchesNumeric) {
  std::mt19937_64 rng(6);
  const std::vector<double> q = {0.7, 0.3};
  std::unique_ptr<ceres::CostFunction> cost(StateKlCost::Create(2, q.data(), nullptr, 1.0));
  std::vector<std::vector<double>> blocks = {random_vector(2, rng)};
  expect_gradients_match(*cost, blocks);
}

// Two per-state transition terms of one frame and a recurrent term of the frame before, stacked
// as the variational problems stack them: every residual and Jacobian entry is the separate
// terms', in the rows each owns (zero elsewhere), and a block whose Jacobian is not asked for
// (a held weight block) is not written.
TEST(StackedCost, EqualsItsPartsEvaluatedSeparately) {
  std::mt19937_64 rng(8);
  const int k = 2, s = 2;
  const TransitionLayout layout(TransitionType::kGated, k, 2);
  std::vector<double> m0 = random_vector(k, rng), l0 = random_vector(k, rng), m1 = random_vector(k, rng),
                      l1 = random_vector(k, rng), m2 = random_vector(k, rng), l2 = random_vector(k, rng);
  std::vector<double> w0 = random_vector(layout.size(), rng, 0.3), w1 = random_vector(layout.size(), rng, 0.3);
  std::vector<double> phi = random_vector(s * k, rng), bias = random_vector(s, rng);
  const std::vector<double> eps1 = random_vector(k, rng, 1.0), eps2 = random_vector(k, rng, 1.0);
  const std::vector<double> q = {0.35, 0.65};
  const double weight0 = q[0], weight1 = q[1], from_weight = 0.4;
  auto parts = [&]() {
    return std::vector<CostTerm>{
        {new TransitionKlCost(layout, {eps1.data(), eps2.data()}, &weight0, 1.0),
         {m0.data(), l0.data(), m1.data(), l1.data(), m2.data(), l2.data(), w0.data()}},
        {new TransitionKlCost(layout, {eps1.data(), eps2.data()}, &weight1, 1.0),
         {m0.data(), l0.data(), m1.data(), l1.data(), m2.data(), l2.data(), w1.data()}},
        {RecurrentStateKlCost::Create(s, k, eps1.data(), q.data(), &from_weight, 1.0),
         {m1.data(), l1.data(), phi.data(), bias.data()}}};
  };
  const CostTerm stacked = stack_terms(parts());
  std::unique_ptr<ceres::CostFunction> owner(stacked.cost);
  ASSERT_EQ(stacked.blocks.size(), 10u);  // six latent blocks, two weight blocks, phi, bias
  ASSERT_EQ(stacked.cost->num_residuals(), 4 * k + 1);

  const int rows = stacked.cost->num_residuals();
  std::vector<std::vector<double>> jac(stacked.blocks.size());
  std::vector<double*> jac_ptr(stacked.blocks.size(), nullptr);
  for (size_t b = 0; b < stacked.blocks.size(); ++b) {
    jac[b].assign(rows * stacked.cost->parameter_block_sizes()[b], -7.0);
    if (stacked.blocks[b] != w1.data()) jac_ptr[b] = jac[b].data();  // w1 held
  }
  std::vector<double> residuals(rows);
  std::vector<const double*> values(stacked.blocks.begin(), stacked.blocks.end());
  ASSERT_TRUE(stacked.cost->Evaluate(values.data(), residuals.data(), jac_ptr.data()));

  int row = 0;
  for (const CostTerm& part : parts()) {
    std::unique_ptr<ceres::CostFunction> cost(part.cost);
    const int n = cost->num_residuals();
    std::vector<std::vector<double>> part_jac;
    std::vector<double*> part_ptr;
    for (size_t j = 0; j < part.blocks.size(); ++j) part_jac.emplace_back(n * cost->parameter_block_sizes()[j]);
    for (auto& j : part_jac) part_ptr.push_back(j.data());
    std::vector<double> part_residuals(n);
    std::vector<const double*> part_values(part.blocks.begin(), part.blocks.end());
    ASSERT_TRUE(cost->Evaluate(part_values.data(), part_residuals.data(), part_ptr.data()));
    for (int r = 0; r < n; ++r) EXPECT_DOUBLE_EQ(residuals[row + r], part_residuals[r]);
    for (size_t b = 0; b < stacked.blocks.size(); ++b) {
      if (!jac_ptr[b]) continue;
      const int cols = stacked.cost->parameter_block_sizes()[b];
      const auto found = std::find(part.blocks.begin(), part.blocks.end(), stacked.blocks[b]);
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < cols; ++c) {
          const double expected = found == part.blocks.end() ? 0.0 : part_jac[found - part.blocks.begin()][r * cols + c];
          EXPECT_DOUBLE_EQ(jac[b][(row + r) * cols + c], expected) << "block " << b << " row " << row + r;
        }
      }
    }
    row += n;
  }
  const auto held = std::find(stacked.blocks.begin(), stacked.blocks.end(), w1.data()) - stacked.blocks.begin();
  for (double v : jac[held]) EXPECT_EQ(v, -7.0);
}

TEST(StackedCost, OneTermIsLeftAsItIs) {
  std::mt19937_64 rng(9);
  const std::vector<double> q = {0.7, 0.3};
  std::vector<double> logits = random_vector(2, rng);
  ceres::CostFunction* cost = StateKlCost::Create(2, q.data(), nullptr, 1.0);
  const CostTerm term = stack_terms({{cost, {logits.data()}}});
  std::unique_ptr<ceres::CostFunction> owner(term.cost);
  EXPECT_EQ(term.cost, cost);
  EXPECT_EQ(term.blocks, std::vector<double*>{logits.data()});
}

// Held blocks are read from their addresses; the free blocks' Jacobians and the residuals are
// the wrapped cost's.
TEST(HeldBlocksCost, EqualsTheWrappedCostInItsFreeBlocks) {
  std::mt19937_64 rng(9);
  const int k = 2, s = 3;
  std::vector<double> mean = random_vector(k, rng), log_sd = random_vector(k, rng);
  std::vector<double> phi = random_vector(s * k, rng), bias = random_vector(s, rng);
  const std::vector<double> eps = random_vector(k, rng, 1.0), q = {0.2, 0.5, 0.3};
  const double weight = 0.7;
  auto make = [&]() { return RecurrentStateKlCost::Create(s, k, eps.data(), q.data(), &weight, 1.0); };
  const CostTerm held = hold_blocks({make(), {mean.data(), log_sd.data(), phi.data(), bias.data()}}, {mean.data(), log_sd.data()});
  std::unique_ptr<ceres::CostFunction> owner(held.cost);
  ASSERT_EQ(held.blocks, (std::vector<double*>{phi.data(), bias.data()}));
  std::unique_ptr<ceres::CostFunction> plain(make());

  std::vector<double> jac_phi(s * k), jac_bias(s), full_phi(s * k), full_bias(s), r(1), full_r(1);
  const double* held_values[] = {phi.data(), bias.data()};
  double* held_jac[] = {jac_phi.data(), jac_bias.data()};
  ASSERT_TRUE(held.cost->Evaluate(held_values, r.data(), held_jac));
  const double* values[] = {mean.data(), log_sd.data(), phi.data(), bias.data()};
  double* jac[] = {nullptr, nullptr, full_phi.data(), full_bias.data()};
  ASSERT_TRUE(plain->Evaluate(values, full_r.data(), jac));
  EXPECT_DOUBLE_EQ(r[0], full_r[0]);
  for (int i = 0; i < s * k; ++i) EXPECT_DOUBLE_EQ(jac_phi[i], full_phi[i]);
  for (int i = 0; i < s; ++i) EXPECT_DOUBLE_EQ(jac_bias[i], full_bias[i]);
  mean[0] += 0.5;  // a held block is read at each evaluation
  ASSERT_TRUE(held.cost->Evaluate(held_values, r.data(), nullptr));
  ASSERT_TRUE(plain->Evaluate(values, full_r.data(), nullptr));
  EXPECT_DOUBLE_EQ(r[0], full_r[0]);
}

}  // namespace
}  // namespace switchdyn
