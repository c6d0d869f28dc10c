// The sampled transition problems of GenerativeProblems: an unbiased, low-variance estimate
// of each state's KL terms over all frames, and on small data the exact terms of every frame
// but the light ones (q_t(s) < kThinningWeight), which are thinned; and
// the transition weights' prior (ElboProblemOptions::transition_prior_sd).

#include <gtest/gtest.h>

#include <random>

#include <ceres/solver.h>

#include "ceres_model/gaussian_kl_cost.h"
#include "solvers/variational/elbo_problem.h"
#include "tests/core/random_transitions.h"

namespace switchdyn {
namespace {

struct Fixture {
  GenerativeParams params;
  RowMatrix data, noise;
  VariationalParams q;

  explicit Fixture(int frames) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0.0, 0.4);
    params = random_transition_params(2, 3, &rng, &normal);
    data = RowMatrix::Zero(frames, 3);
    noise = RowMatrix::Zero(frames, 2);
    q.mean = RowMatrix(frames, 2);
    q.log_sd = RowMatrix::Constant(frames, 2, -1.0);
    q.state_prob = RowMatrix(frames, 2);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (int t = 0; t < frames; ++t) {
      q.mean(t, 0) = std::sin(0.05 * t), q.mean(t, 1) = std::cos(0.05 * t);
      noise(t, 0) = normal(rng), noise(t, 1) = normal(rng);
      // Uneven weights, some frames heavier than the sampling step.
      const double p = t % 97 == 0 ? 1.0 : uniform(rng) * uniform(rng);
      q.state_prob(t, 0) = p, q.state_prob(t, 1) = 1.0 - p;
    }
  }
  std::vector<SequenceTerms> terms() { return {{&data, &q, &noise, 0, -1}}; }
};

double cost_of(ceres::Problem& problem) {
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

// Every transition term of state s over all frames, weighted by q_t(s): what the thinned
// problem estimates.
double exact_transition_cost(Fixture& f, int state) {
  double cost = 0.0;
  for (int t = 2; t < f.q.num_frames(); ++t) {
    const TransitionKlCost term(f.params.layout(), {f.noise.row(t - 1).data(), f.noise.row(t - 2).data()},
                                &f.q.state_prob(t, state), 1.0);
    const double* blocks[] = {f.q.mean.row(t).data(),     f.q.log_sd.row(t).data(),     f.q.mean.row(t - 1).data(),
                              f.q.log_sd.row(t - 1).data(), f.q.mean.row(t - 2).data(), f.q.log_sd.row(t - 2).data(),
                              f.params.transition[state].data()};
    Eigen::VectorXd r(term.num_residuals());
    term.Evaluate(blocks, r.data(), nullptr);
    cost += 0.5 * r.squaredNorm();
  }
  return cost;
}

TEST(GenerativeProblems, SampledTransitionTermsEstimateTheFullTermsWithoutBias) {
  Fixture f(3000);
  ElboProblemOptions sampled_options;
  sampled_options.transition_frames = 200;
  const std::vector<SequenceTerms> terms = f.terms();
  GenerativeProblems sampled(&f.params, terms, sampled_options);
  std::mt19937_64 rng(1);
  for (int state = 0; state < 2; ++state) {
    const double full = exact_transition_cost(f, state);
    double sum = 0.0;
    const int draws = 40;
    for (int d = 0; d < draws; ++d) {
      sampled.sample_transition_frames(&rng);
      EXPECT_LE(sampled.num_residual_blocks(state), 200);
      const double estimate = cost_of(sampled.problem(state));
      EXPECT_NEAR(estimate, full, 0.15 * full) << "state " << state << " draw " << d;
      sum += estimate;
    }
    EXPECT_NEAR(sum / draws, full, 0.02 * full) << "state " << state;
  }
}

// Without a sample, the frames with q_t(s) >= kThinningWeight keep their exact terms and the
// lighter ones are thinned: fewer terms, the cost within the thinned frames' own share of it,
// and no draw from rng (the fit's noise stream is the one without thinning).
TEST(GenerativeProblems, SmallDataKeepsHeavyFramesExactAndThinsTheLightOnes) {
  Fixture f(150);
  ElboProblemOptions options;
  options.transition_frames = 1024;
  const std::vector<SequenceTerms> terms = f.terms();
  GenerativeProblems problems(&f.params, terms, options);
  std::mt19937_64 rng(3);
  const std::mt19937_64 untouched = rng;
  problems.sample_transition_frames(&rng);
  EXPECT_EQ(rng, untouched);
  for (int state = 0; state < 2; ++state) {
    int heavy = 0;
    Fixture light = f;  // the light frames' terms alone: the heavy ones at weight 0
    for (int t = 0; t < 150; ++t) {
      if (f.q.state_prob(t, state) >= GenerativeProblems::kThinningWeight) {
        heavy += t >= 2;
        light.q.state_prob(t, state) = 0.0;
      }
    }
    const double light_share = exact_transition_cost(light, state);
    ASSERT_LT(heavy, 150 - 2) << "the fixture has light frames";
    EXPECT_GE(problems.num_residual_blocks(state), heavy);
    EXPECT_LT(problems.num_residual_blocks(state), 150 - 2);
    const double full = exact_transition_cost(f, state);
    EXPECT_NEAR(cost_of(problems.problem(state)), full, light_share + 1e-9) << "state " << state;
  }
}

// A sample of more than half the frames would save little and add its noise: up to twice the
// budget every frame stays, beyond it the sample is drawn.
TEST(GenerativeProblems, SamplesOnlyWhereTheBudgetIsAtMostHalfTheFrames) {
  for (const int frames : {300, 402, 403, 600}) {
    Fixture f(frames);
    ElboProblemOptions options;
    options.transition_frames = 200;
    const std::vector<SequenceTerms> terms = f.terms();
    GenerativeProblems problems(&f.params, terms, options);
    std::mt19937_64 rng(5);
    problems.sample_transition_frames(&rng);
    const bool sampled = frames - 2 > 2 * options.transition_frames;  // frames after max(lags)
    if (sampled) {
      EXPECT_LE(problems.num_residual_blocks(0), 200) << frames << " frames";
    } else {  // every frame but the thinned light ones
      EXPECT_GT(problems.num_residual_blocks(0), 200) << frames << " frames";
    }
  }
}

TEST(GenerativeProblems, TransitionPriorAddsItsTermAndHoldsAStateWithoutFramesAtItsCentre) {
  Fixture f(200);
  for (int t = 0; t < 200; ++t) f.q.state_prob(t, 0) = 1.0, f.q.state_prob(t, 1) = 0.0;  // state 1 has no frame
  const std::vector<SequenceTerms> terms = f.terms();
  ElboProblemOptions plain, with_prior;
  with_prior.transition_prior_sd = 0.5;
  with_prior.transition_prior_centre.assign(f.params.transition[0].size(), 0.0);
  for (size_t i = 0; i < with_prior.transition_prior_centre.size(); ++i) with_prior.transition_prior_centre[i] = 0.01 * i;
  GenerativeProblems without(&f.params, terms, plain);
  GenerativeProblems with(&f.params, terms, with_prior);
  const std::vector<double>& centre = with_prior.transition_prior_centre;
  double squared = 0.0;
  for (size_t i = 0; i < centre.size(); ++i) squared += std::pow(f.params.transition[0][i] - centre[i], 2);
  EXPECT_NEAR(cost_of(with.problem(0)) - cost_of(without.problem(0)), squared / (2 * 0.5 * 0.5), 1e-9);

  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &with.problem(1), &summary);
  for (size_t i = 0; i < centre.size(); ++i) EXPECT_NEAR(f.params.transition[1][i], centre[i], 1e-6) << "weight " << i;
}

}  // namespace
}  // namespace switchdyn
