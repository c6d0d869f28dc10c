// The round's solve of one state's transition weights, with q(z) held, where the block is too
// large for a dense step (kDenseGenerativeLimit): the Levenberg-Marquardt steps that Ceres'
// CGNR path takes on that problem (Jacobi scaling, an inexact step by conjugate gradients on
// the normal equations, the same trust-region rule), with each frame's Jacobian
// kept in the factored form of its network (FactoredWeightJacobian). Ceres' CGNR multiplies by
// the dense 2K x P rows of every frame, 40 times per step; the factored rows cost about a tenth
// of that (K = 10), and nothing is copied into a block-sparse matrix.
#ifndef SWITCHDYN_SOLVERS_TRAIN_TRANSITION_WEIGHT_SOLVER_H_
#define SWITCHDYN_SOLVERS_TRAIN_TRANSITION_WEIGHT_SOLVER_H_

#include "solvers/train/fit.h"
#include "solvers/variational/elbo_problem.h"

namespace switchdyn {

// Up to `accepted_steps` accepted steps (and at most as many rejected ones again plus
// `extra_tries`) on terms' weights from the trust-region radius *radius, which is left where
// the last step put it (as TrustRegionMemory carries Ceres'). The solve's times are added to
// *times. A start where a term is not finite takes no step.
void solve_transition_weights(const TransitionWeightTerms& terms, int accepted_steps, int extra_tries, double* radius,
                              SolveTimes* times);

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_TRANSITION_WEIGHT_SOLVER_H_
