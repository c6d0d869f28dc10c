// The round's solve of one variational problem (q(z) of a sequence or chunk, the generative
// blocks held): the Levenberg-Marquardt steps that Ceres' SPARSE_NORMAL_CHOLESKY path takes
// (Jacobi scaling, the exact step of the damped normal equations, the same trust-region rule),
// with the normal equations kept as the band they are. Frames couple only through the lags, so
// with the blocks in frame order J^T J is a band of (max lag + 1) frames' width; Ceres forms it
// as a general block-sparse product and factors it with a sparse Cholesky (its symbolic
// analysis redone at every solve, the product at every rejected step too). Here each residual
// block's J_b^T J_b goes straight into the band, which a banded Cholesky factors; a rejected
// step refactors the damped band without evaluating anything.
#ifndef SWITCHDYN_SOLVERS_TRAIN_BANDED_VARIATIONAL_SOLVER_H_
#define SWITCHDYN_SOLVERS_TRAIN_BANDED_VARIATIONAL_SOLVER_H_

#include <ceres/problem.h>

#include <memory>
#include <vector>

#include "solvers/train/fit.h"

namespace switchdyn {

// Up to `accepted_steps` accepted steps (at most 2 * accepted_steps + extra_tries in all) on
// *problem from the trust-region radius *radius, which is left where the last step put it.
// `order` lists every parameter block the solve moves, in frame order; the others must be
// constant. False, with nothing done, where the problem does not have the band structure (a
// free block not in `order`, a loss function, or a residual block whose blocks lie further
// apart than max_band columns): the caller then solves it with Ceres. The solve's times are
// added to *times.
bool solve_banded(ceres::Problem* problem, const std::vector<double*>& order, int max_band, int accepted_steps,
                  int extra_tries, double* radius, SolveTimes* times);

// solve_banded's layout (which columns each residual block reaches) built once for a problem
// that is solved round after round: reading it back from Ceres' problem at every solve cost
// about a twentieth of a fit. Valid while the problem keeps the residual blocks and the
// held/free blocks it had at create(); the blocks' values, and what the costs read, may change.
class BandedVariationalSolver {
 public:
  // Null where solve_banded would return false.
  static std::unique_ptr<BandedVariationalSolver> create(ceres::Problem* problem, const std::vector<double*>& order,
                                                         int max_band);
  ~BandedVariationalSolver();
  // The steps solve_banded takes, from the blocks' values now.
  void solve(int accepted_steps, int extra_tries, double* radius, SolveTimes* times);

 private:
  BandedVariationalSolver();
  struct Problem;
  std::unique_ptr<Problem> problem_;
};

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_BANDED_VARIATIONAL_SOLVER_H_
