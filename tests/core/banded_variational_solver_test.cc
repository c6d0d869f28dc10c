// solve_banded takes the steps that Ceres' Levenberg-Marquardt takes with its sparse normal
// Cholesky (solve_part's variational path) on a banded problem with a held block, with
// residual blocks over neighbouring frames and over frames two apart, and where a column
// reaches less far below the diagonal than the column before it (the factor's envelope); it
// declines the problems that are not banded; a kept BandedVariationalSolver takes the same
// steps as a fresh solve_banded, solve after solve.

#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include <cmath>
#include <random>

#include "solvers/train/banded_variational_solver.h"
#include "solvers/train/round_solver.h"

namespace switchdyn {
namespace {

// r = (x_t - sin(x_{t-1}) - 0.5 x_{t-2} * y_t) over 2-value blocks: frames coupled two back.
struct ChainCost {
  template <typename T>
  bool operator()(const T* now, const T* one_back, const T* two_back, T* r) const {
    using std::sin;
    r[0] = now[0] - sin(one_back[0]) - T(0.5) * two_back[1] * now[1];
    r[1] = now[1] - T(0.3) * one_back[1] * one_back[1] + T(0.1) * two_back[0];
    r[2] = T(0.2) * (now[0] * now[1] - T(target_));
    return true;
  }
  double target_;
};

struct PriorCost {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = x[0] - T(1.0);
    r[1] = x[1] + T(0.5);
    return true;
  }
};

// r = (x_t - 0.4 x_{t-2}^2) over two blocks that a free block lies between: its Jacobian's
// columns are not one run of the problem's. Its last row is zero, residual and Jacobian, as a
// transition term of negligible weight is: the solver leaves such rows out.
struct SkipCost {
  template <typename T>
  bool operator()(const T* now, const T* two_back, T* r) const {
    r[0] = T(0.5) * (now[0] - T(0.4) * two_back[0] * two_back[0]);
    r[1] = T(0.5) * (now[1] - T(0.4) * two_back[1] * two_back[0]);
    r[2] = T(0.0);
    return true;
  }
};

struct Chain {
  std::vector<std::vector<double>> blocks;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<double*> order;

  explicit Chain(int frames, bool with_far_term = false, bool with_skips = false) : blocks(frames) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (auto& b : blocks) b = {normal(rng), normal(rng)};
    problem = std::make_unique<ceres::Problem>();
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 2, 2>(new PriorCost), nullptr, blocks[0].data());
    for (int t = 2; t < frames; ++t) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ChainCost, 3, 2, 2, 2>(new ChainCost{std::sin(0.3 * t)}),
                                nullptr, blocks[t].data(), blocks[t - 1].data(), blocks[t - 2].data());
    }
    for (int t = 4; with_skips && t < frames; t += 3) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SkipCost, 3, 2, 2>(new SkipCost), nullptr,
                                blocks[t].data(), blocks[t - 2].data());
    }
    if (with_far_term) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ChainCost, 3, 2, 2, 2>(new ChainCost{0.0}), nullptr,
                                blocks[frames - 1].data(), blocks[frames / 2].data(), blocks[0].data());
    }
    problem->SetParameterBlockConstant(blocks[1].data());  // a held block inside the band
    for (auto& b : blocks) order.push_back(b.data());
  }
  std::vector<double> values() const {
    std::vector<double> out;
    for (const auto& b : blocks) out.insert(out.end(), b.begin(), b.end());
    return out;
  }
  void set(const std::vector<double>& v) {
    for (size_t t = 0; t < blocks.size(); ++t) blocks[t] = {v[2 * t], v[2 * t + 1]};
  }
};

constexpr int kBand = 3 * 2 - 1;  // three frames of two values: the reach below the diagonal

TEST(BandedVariationalSolver, TakesCeresSparseCholeskyStepsFromTheSameRadius) {
  for (bool with_skips : {false, true}) {
    Chain chain(60, false, with_skips);
    const std::vector<double> start = chain.values();
    for (int steps : {1, 2, 5}) {
      for (double initial_radius : {1e4, 0.05}) {
        chain.set(start);
        TrustRegionMemory memory;
        memory.set_radius(initial_radius);
        SolveTimes ceres_times, own_times;
        solve_part(chain.problem.get(), steps, 1, &memory, &ceres_times);
        const std::vector<double> by_ceres = chain.values();
        chain.set(start);
        double radius = initial_radius;
        ASSERT_TRUE(solve_banded(chain.problem.get(), chain.order, kBand, steps, kExtraTries, &radius, &own_times));
        const std::vector<double> own = chain.values();
        double moved = 0.0, apart = 0.0;
        for (size_t i = 0; i < start.size(); ++i) {
          moved = std::max(moved, std::abs(by_ceres[i] - start[i]));
          apart = std::max(apart, std::abs(own[i] - by_ceres[i]));
        }
        const std::string where = std::to_string(steps) + " steps from radius " + std::to_string(initial_radius) +
                                  (with_skips ? ", blocks two apart" : "");
        EXPECT_GT(moved, 1e-3) << where;
        EXPECT_LT(apart, 1e-9 * moved) << where;
        EXPECT_NEAR(std::log(radius), std::log(memory.radius()), 1e-9) << where;
        EXPECT_EQ(start[2], own[2]) << "the held block moved";
        EXPECT_EQ(own_times.solves, 1);
      }
    }
  }
}

// Every third frame t - 2 is joined to t - 1 and to t by two terms, t - 1 and t to nothing
// else: frame t - 1's own terms reach only itself, but the factor fills in between t - 1 and t
// through t - 2 (its envelope must take the reach of the column before).
TEST(BandedVariationalSolver, FillsInWhereAColumnReachesLessFarThanTheOneBefore) {
  std::vector<std::vector<double>> blocks(30);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& b : blocks) b = {normal(rng), normal(rng)};
  ceres::Problem problem;
  std::vector<double*> order;
  for (auto& b : blocks) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 2, 2>(new PriorCost), nullptr, b.data());
    order.push_back(b.data());
  }
  for (int t = 2; t < 30; t += 3) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SkipCost, 3, 2, 2>(new SkipCost), nullptr,
                             blocks[t].data(), blocks[t - 2].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SkipCost, 3, 2, 2>(new SkipCost), nullptr,
                             blocks[t - 1].data(), blocks[t - 2].data());
  }
  std::vector<double> start;
  for (const auto& b : blocks) start.insert(start.end(), b.begin(), b.end());
  auto values = [&]() {
    std::vector<double> out;
    for (const auto& b : blocks) out.insert(out.end(), b.begin(), b.end());
    return out;
  };
  auto reset = [&]() {
    for (size_t t = 0; t < blocks.size(); ++t) blocks[t] = {start[2 * t], start[2 * t + 1]};
  };
  TrustRegionMemory memory;
  memory.set_radius(1e4);
  SolveTimes times;
  solve_part(&problem, 2, 1, &memory, &times);
  const std::vector<double> by_ceres = values();
  reset();
  double radius = 1e4;
  ASSERT_TRUE(solve_banded(&problem, order, kBand, 2, kExtraTries, &radius, &times));
  const std::vector<double> own = values();
  double moved = 0.0, apart = 0.0;
  for (size_t i = 0; i < start.size(); ++i) {
    moved = std::max(moved, std::abs(by_ceres[i] - start[i]));
    apart = std::max(apart, std::abs(own[i] - by_ceres[i]));
  }
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(apart, 1e-9 * moved);
}

TEST(BandedVariationalSolver, KeptLayoutTakesTheStepsOfAFreshSolve) {
  Chain kept(50, false, true), fresh(50, false, true);
  const std::unique_ptr<BandedVariationalSolver> solver = BandedVariationalSolver::create(kept.problem.get(), kept.order, kBand);
  ASSERT_NE(solver, nullptr);
  double kept_radius = 0.5, fresh_radius = 0.5;
  SolveTimes kept_times, fresh_times;
  for (int solve = 0; solve < 4; ++solve) {
    solver->solve(2, kExtraTries, &kept_radius, &kept_times);
    ASSERT_TRUE(solve_banded(fresh.problem.get(), fresh.order, kBand, 2, kExtraTries, &fresh_radius, &fresh_times));
    EXPECT_EQ(kept.values(), fresh.values()) << "solve " << solve;
    EXPECT_EQ(kept_radius, fresh_radius) << "solve " << solve;
  }
  EXPECT_NE(kept.values(), Chain(50, false, true).values());
  EXPECT_EQ(kept_times.solves, 4);
  EXPECT_EQ(kept_times.iterations, fresh_times.iterations);
}

TEST(BandedVariationalSolver, DeclinesProblemsThatAreNotBanded) {
  Chain far(40, true);
  const std::vector<double> start = far.values();
  double radius = 1e4;
  SolveTimes times;
  EXPECT_FALSE(solve_banded(far.problem.get(), far.order, kBand, 2, kExtraTries, &radius, &times));
  EXPECT_EQ(far.values(), start);
  Chain chain(40);
  std::vector<double*> missing(chain.order.begin() + 1, chain.order.end());  // a free block left out
  EXPECT_FALSE(solve_banded(chain.problem.get(), missing, kBand, 2, kExtraTries, &radius, &times));
  EXPECT_FALSE(solve_banded(chain.problem.get(), chain.order, kBand - 1, 2, kExtraTries, &radius, &times));
  EXPECT_EQ(BandedVariationalSolver::create(chain.problem.get(), missing, kBand), nullptr);
  EXPECT_EQ(chain.values(), Chain(40).values());
  EXPECT_EQ(times.solves, 0);
}

}  // namespace
}  // namespace switchdyn
