// solve_transition_weights takes the steps that Ceres' Levenberg-Marquardt takes on the same
// transition-weight problem (solve_part with the generative solves' linear solver, conjugate
// gradients above kDenseGenerativeLimit weights): K = 5 and K = 10, with and without the
// weights' prior.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "solvers/train/round_solver.h"
#include "solvers/train/transition_weight_solver.h"
#include "solvers/variational/elbo_problem.h"
#include "tests/core/random_transitions.h"

namespace switchdyn {
namespace {

struct Fixture {
  GenerativeParams params;
  RowMatrix data, noise;
  VariationalParams q;

  Fixture(int latent_dim, int frames) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal(0.0, 0.3);
    params = random_transition_params(latent_dim, 3, &rng, &normal);
    data = RowMatrix::Zero(frames, 3);
    noise = RowMatrix::Zero(frames, latent_dim);
    q.mean = RowMatrix(frames, latent_dim);
    q.log_sd = RowMatrix::Constant(frames, latent_dim, -1.5);
    q.state_prob = RowMatrix(frames, 2);
    for (int t = 0; t < frames; ++t) {
      for (int i = 0; i < latent_dim; ++i) {
        q.mean(t, i) = std::sin(0.07 * t * (1 + 0.3 * i) + i);
        noise(t, i) = normal(rng);
      }
      const double p = 0.5 + 0.45 * std::sin(0.1 * t);
      q.state_prob(t, 0) = p, q.state_prob(t, 1) = 1.0 - p;
    }
  }
  std::vector<SequenceTerms> terms() { return {{&data, &q, &noise, 0, -1}}; }
};

struct Case {
  int latent_dim;
  bool prior;
};

class TransitionWeightSolverTest : public ::testing::TestWithParam<Case> {};

TEST_P(TransitionWeightSolverTest, TakesCeresStepsFromTheSameRadius) {
  const Case c = GetParam();
  Fixture f(c.latent_dim, 120);
  const std::vector<SequenceTerms> terms = f.terms();
  ElboProblemOptions options;
  if (c.prior) {
    options.transition_prior_sd = 0.5;
    options.transition_prior_centre.assign(f.params.transition[0].size(), 0.05);
  }
  GenerativeProblems problems(&f.params, terms, options);
  ASSERT_GT(f.params.layout().size(), kDenseGenerativeLimit);
  const std::vector<double> start = f.params.transition[0];
  for (int steps : {1, 4}) {
    for (double initial_radius : {1e4, 0.3}) {
      f.params.transition[0] = start;
      TrustRegionMemory ceres_memory;
      ceres_memory.set_radius(initial_radius);
      SolveTimes ceres_times, own_times;
      solve_part(&problems.problem(0), steps, 1, &ceres_memory, &ceres_times, true);
      const std::vector<double> by_ceres = f.params.transition[0];

      f.params.transition[0] = start;
      const TransitionWeightTerms* own_terms = problems.transition_terms(0);
      ASSERT_NE(own_terms, nullptr);
      EXPECT_EQ(own_terms->prior != nullptr, c.prior);
      double radius = initial_radius;
      solve_transition_weights(*own_terms, steps, kExtraTries, &radius, &own_times);
      double moved = 0.0, apart = 0.0;
      for (size_t i = 0; i < start.size(); ++i) {
        moved = std::max(moved, std::abs(by_ceres[i] - start[i]));
        apart = std::max(apart, std::abs(f.params.transition[0][i] - by_ceres[i]));
      }
      const std::string where = std::to_string(steps) + " steps from radius " + std::to_string(initial_radius);
      EXPECT_GT(moved, 1e-3) << where;
      // Every first step agrees to rounding. Later steps can part by more, where rounding tips
      // a stop of the inner iterations one way or the other (seen: 3e-4).
      const bool to_rounding = steps == 1;
      EXPECT_LT(apart, (to_rounding ? 1e-9 : 1e-3) * moved) << where;
      EXPECT_NEAR(std::log(radius), std::log(ceres_memory.radius()), to_rounding ? 1e-9 : 1e-2) << where;
    }
  }
  EXPECT_EQ(problems.transition_terms(2), nullptr);  // a switching problem
}

INSTANTIATE_TEST_SUITE_P(ConjugateGradients, TransitionWeightSolverTest,
                         ::testing::Values(Case{5, false}, Case{5, true}, Case{10, false}, Case{10, true}));

}  // namespace
}  // namespace switchdyn
