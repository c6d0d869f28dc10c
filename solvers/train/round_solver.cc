#include "solvers/train/round_solver.h"

#include <ceres/solver.h>
#include <ceres/version.h>

#include <algorithm>

namespace switchdyn {
namespace {

// Ends a solve after a number of accepted steps: the round's budget is steps taken, and a
// rejected step (after which Ceres shrinks the radius and re-solves with the same Jacobian)
// does not use it up, so a round whose first tries overshoot still moves.
class StopAfterAcceptedSteps : public ceres::IterationCallback {
 public:
  explicit StopAfterAcceptedSteps(int steps) : steps_(steps) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && summary.step_is_successful) ++accepted_;
    return accepted_ >= steps_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  int steps_, accepted_ = 0;
};

// Sum of the sizes of the parameter blocks a solve of problem may move.
int free_parameters(const ceres::Problem& problem) {
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  int n = 0;
  for (double* block : blocks) {
    if (!problem.IsParameterBlockConstant(block)) n += problem.ParameterBlockSize(block);
  }
  return n;
}

// The linear solver of a generative solve: each such problem has one dense weight block, so
// the normal equations are a dense P x P matrix. Up to a few hundred weights, forming and
// factoring it (Eigen GEMM) is cheapest; beyond, forming it over thousands of residuals costs
// O(rows P^2) per step (seconds at P = 762, K = 10), while conjugate gradients on J itself cost
// O(rows P) per inner iteration. No preconditioner: Ceres' Jacobi preconditioner for a single
// block is that block's full P x P matrix, the very cost avoided. An inexact step is enough:
// the trust region judges it like any other.
void configure_generative_solver(int parameters, ceres::Solver::Options* options) {
  if (parameters <= kDenseGenerativeLimit) {
    options->linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    return;
  }
  options->linear_solver_type = ceres::CGNR;
  options->preconditioner_type = ceres::IDENTITY;
  options->max_linear_solver_iterations = 20;
}

// The sparse Cholesky of the banded variational solves: CXSparse's simplicial factorisation
// where this Ceres has it (Ceres 2.1; 2.2 dropped it). CHOLMOD's supernodal factorisation, the
// default, opens an OpenMP region of a fixed 4 threads for each supernode whatever
// OMP_NUM_THREADS says, and on these narrow bands that is mostly thread wake-ups and page
// faults. Not Eigen's simplicial factorisation, as fast as CXSparse's: Ceres' Eigen path frees
// memory that its inlined Eigen templates allocated differently in this binary (an
// AddressSanitizer bad-free).
ceres::SparseLinearAlgebraLibraryType banded_sparse_library() {
#if CERES_VERSION_MAJOR == 2 && CERES_VERSION_MINOR < 2
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::CX_SPARSE)) return ceres::CX_SPARSE;
#endif
  return ceres::SUITE_SPARSE;
}

void add_summary(const ceres::Solver::Summary& summary, SolveTimes* times) {
  ++times->solves;
  times->iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
  times->total += summary.total_time_in_seconds;
  times->linear_solver += summary.linear_solver_time_in_seconds;
  times->jacobian_evaluation += summary.jacobian_evaluation_time_in_seconds;
  times->residual_evaluation += summary.residual_evaluation_time_in_seconds;
}

}  // namespace

// Sparse normal Cholesky by default: the variational problems are banded (frames couple only
// through the lags). `generative`: the linear solver of configure_generative_solver. The
// solve's times are added to *times.
void solve_part(ceres::Problem* problem, int iterations, int num_threads, TrustRegionMemory* memory,
                SolveTimes* times, bool generative) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.sparse_linear_algebra_library_type = banded_sparse_library();
  if (generative) configure_generative_solver(free_parameters(*problem), &options);
  // Up to `iterations` accepted steps, and at most `iterations` + kExtraTries rejected ones.
  // With as many rejections as steps only, a fresh noise draw far from the last one can end a
  // round without a step, and the generative solve then fits the draw that the variational
  // solve has not absorbed (the ELBO falls sharply in that round); ten extra tries let the
  // variational solve find its step.
  StopAfterAcceptedSteps stop(iterations);
  options.max_num_iterations = 2 * iterations + kExtraTries;
  options.num_threads = num_threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.initial_trust_region_radius = std::clamp(memory->radius(), 1e-8, 1e8);
  options.callbacks.push_back(memory);
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  add_summary(summary, times);
}

void solve_part(ceres::Problem* problem, const RoundSettings& settings, TrustRegionMemory* memory, SolveTimes* times) {
  solve_part(problem, settings.iterations, settings.num_threads, memory, times);
}

// The problem options a round's settings ask for (every field named: the struct grows).
ElboProblemOptions elbo_problem_options(const RoundSettings& settings) {
  ElboProblemOptions options;
  options.kl_weight = settings.kl_weight;
  options.sampled_reconstruction = settings.sampled_reconstruction;
  options.learn_initial_priors = settings.learn_initial_priors;
  options.transition_frames = settings.transition_frames;
  options.min_state_weight = settings.min_state_weight;
  if (settings.train) {
    options.transition_prior_centre = settings.transition_prior_centre;
    options.transition_prior_sd = settings.transition_prior_sd;
  }
  return options;
}

}  // namespace switchdyn
