// A long sequence's variational solve in chunks (VariationalProblem's chunk constructor, what
// SplitSolver uses beyond kChunkFrames): each chunk's objective has the same gradient in its
// own blocks as the whole sequence's, so chunk solves are exact block-coordinate steps, and
// alternating them reaches the whole problem's optimum.

#include <gtest/gtest.h>

#include <random>

#include <ceres/solver.h>

#include "ceres_model/frame_reconstruction_cost.h"
#include "solvers/train/round_solver.h"
#include "solvers/variational/elbo_problem.h"
#include "tests/core/random_transitions.h"

namespace switchdyn {
namespace {

struct Fixture {
  GenerativeParams params;
  RowMatrix data, noise;
  VariationalParams q;

  explicit Fixture(int frames) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal(0.0, 0.3);
    params = random_transition_params(2, 4, &rng, &normal);
    for (auto& block : params.switch_weights) {
      for (double& w : block) w = normal(rng);
    }
    Eigen::MatrixXd w(4, 2);
    w << 1.0, 0.2, -0.3, 0.8, 0.5, 0.5, 0.1, -1.0;
    params.set_emission(w, Eigen::VectorXd::Constant(4, 0.1));
    params.obs_sd = 0.2;
    data = RowMatrix(frames, 4);
    noise = RowMatrix(frames, 2);
    q.mean = RowMatrix::Zero(frames, 2);
    q.log_sd = RowMatrix::Constant(frames, 2, -1.0);
    q.state_prob = RowMatrix(frames, 2);
    for (int t = 0; t < frames; ++t) {
      const Eigen::Vector2d z(std::sin(0.07 * t), std::cos(0.05 * t));
      data.row(t) = (w * z).transpose().array() + 0.1 + normal(rng) * 0.2;
      noise(t, 0) = normal(rng), noise(t, 1) = normal(rng);
      const double p = (t / 40) % 2 == 0 ? 0.9 : 0.2;
      q.state_prob(t, 0) = p, q.state_prob(t, 1) = 1.0 - p;
    }
    q.mean.col(0) = data.col(0), q.mean.col(1) = data.col(1);
  }
  SequenceTerms terms(int first_free = 0, int end = -1) { return {&data, &q, &noise, first_free, end}; }
};

// Cost and gradient of problem at the current parameter values; gradient by free block.
double evaluate(ceres::Problem& problem, std::vector<double>* gradient, std::vector<double*>* blocks) {
  ceres::Problem::EvaluateOptions options;
  problem.GetParameterBlocks(blocks);
  std::vector<double*> free;
  for (double* b : *blocks) {
    if (!problem.IsParameterBlockConstant(b)) free.push_back(b);
  }
  *blocks = free;
  options.parameter_blocks = free;
  double cost = 0.0;
  problem.Evaluate(options, &cost, nullptr, gradient, nullptr);
  return cost;
}

TEST(VariationalChunks, ChunkGradientIsTheWholeSequencesInItsBlocks) {
  Fixture f(300);
  ElboProblemOptions options;
  VariationalProblem whole(&f.params, f.terms(), options);
  std::vector<double> whole_gradient, chunk_gradient;
  std::vector<double*> whole_blocks, chunk_blocks;
  evaluate(whole.problem(), &whole_gradient, &whole_blocks);
  FrameProjections projections(f.data, 2);
  projections.update(f.params.emission_matrix(), f.params.emission_bias(), f.params.obs_sd);
  VariationalProblem chunk(&f.params, f.terms(100, 200), options, projections, 202);
  evaluate(chunk.problem(), &chunk_gradient, &chunk_blocks);
  ASSERT_EQ(chunk_blocks.size(), 2u * 100);  // mean and log sd of frames 100..199
  for (size_t b = 0; b < chunk_blocks.size(); ++b) {
    const auto at = std::find(whole_blocks.begin(), whole_blocks.end(), chunk_blocks[b]);
    ASSERT_NE(at, whole_blocks.end());
    const size_t w = static_cast<size_t>(at - whole_blocks.begin());
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(chunk_gradient[2 * b + i], whole_gradient[2 * w + i], 1e-9 * (1 + std::abs(whole_gradient[2 * w + i])))
          << "block " << b << " entry " << i;
    }
  }
  // Without the coupled frames after it, the gradient of the chunk's last frames would differ.
  VariationalProblem cut(&f.params, f.terms(100, 200), options, projections, 200);
  std::vector<double> cut_gradient;
  std::vector<double*> cut_blocks;
  evaluate(cut.problem(), &cut_gradient, &cut_blocks);
  double difference = 0.0;
  for (size_t e = 0; e < cut_gradient.size(); ++e) difference += std::abs(cut_gradient[e] - chunk_gradient[e]);
  EXPECT_GT(difference, 1e-6);
}

TEST(VariationalChunks, AlternatingChunkSolvesReachTheWholeProblemsOptimum) {
  ElboProblemOptions options;
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = 200;
  solver.function_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;

  Fixture whole_fit(300);
  VariationalProblem whole(&whole_fit.params, whole_fit.terms(), options);
  ceres::Solve(solver, &whole.problem(), &summary);
  const double optimum = summary.final_cost;

  Fixture chunked(300);
  FrameProjections projections(chunked.data, 2);
  projections.update(chunked.params.emission_matrix(), chunked.params.emission_bias(), chunked.params.obs_sd);
  solver.max_num_iterations = 5;
  for (int sweep = 0; sweep < 30; ++sweep) {
    for (int parity = 0; parity < 2; ++parity) {
      for (int c = parity; c < 3; c += 2) {
        VariationalProblem chunk(&chunked.params, chunked.terms(100 * c, 100 * c + 100), options, projections,
                                 std::min(300, 100 * c + 102));
        ceres::Solve(solver, &chunk.problem(), &summary);
      }
    }
  }
  VariationalProblem check(&chunked.params, chunked.terms(), options);
  std::vector<double> gradient;
  std::vector<double*> blocks;
  const double reached = evaluate(check.problem(), &gradient, &blocks);
  EXPECT_NEAR(reached, optimum, 1e-6 * std::abs(optimum));
  EXPECT_NEAR((chunked.q.mean - whole_fit.q.mean).cwiseAbs().maxCoeff(), 0.0, 1e-4);
  EXPECT_NEAR((chunked.q.log_sd - whole_fit.q.log_sd).cwiseAbs().maxCoeff(), 0.0, 1e-4);
}

// SplitSolver solves a sequence longer than its chunk as chunks: its rounds reach the optimum
// of the whole sequence's problem solved at once, whatever the thread count.
TEST(VariationalChunks, SplitSolverOnALongSequenceReachesTheWholeProblemsOptimum) {
  const int frames = 4400;  // two chunks
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = 100;
  solver.function_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  Fixture whole_fit(frames);
  ElboProblemOptions options;
  VariationalProblem whole(&whole_fit.params, whole_fit.terms(), options);
  ceres::Solve(solver, &whole.problem(), &summary);
  const double optimum = summary.final_cost;

  std::vector<RowMatrix> means;
  for (const int threads : {1, 2}) {
    Fixture chunked(frames);
    RoundSettings settings{};
    settings.iterations = 2;
    settings.kl_weight = 1.0;
    settings.train = false;
    settings.num_threads = threads;
    SplitSolver split(&chunked.params, {chunked.terms()}, settings);
    for (int round = 0; round < 25; ++round) split.solve_variational();
    EXPECT_EQ(split.radii().size(), 2u);  // one trust region per chunk
    VariationalProblem check(&chunked.params, chunked.terms(), options);
    std::vector<double> gradient;
    std::vector<double*> blocks;
    EXPECT_NEAR(evaluate(check.problem(), &gradient, &blocks), optimum, 1e-6 * std::abs(optimum)) << threads;
    EXPECT_LT((chunked.q.mean - whole_fit.q.mean).cwiseAbs().maxCoeff(), 1e-3) << threads;
    means.push_back(chunked.q.mean);
  }
  EXPECT_EQ(means[0], means[1]);  // the same steps on one thread or two
}

}  // namespace
}  // namespace switchdyn
