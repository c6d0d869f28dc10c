#pragma once
// A cost with some of its parameter blocks held: those are read from their fixed addresses at
// each evaluation, and the cost exposes only the others to Ceres. The objective and the
// Jacobian of the free blocks are the wrapped cost's; what changes is that a problem that holds
// every per-frame block (the generative solves, q(z) fixed) no longer carries a Ceres
// parameter block per frame, nor a residual block per frame once such terms are stacked.

#include <ceres/cost_function.h>

#include <memory>
#include <vector>

#include "ceres_model/stacked_cost.h"

namespace switchdyn {

class HeldBlocksCost : public ceres::CostFunction {
 public:
  // Takes ownership of term.cost; the blocks of term found in `held` are held.
  HeldBlocksCost(const CostTerm& term, const std::vector<const double*>& held, std::vector<double*>* free_blocks);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
  std::vector<const double*> blocks_;  // every block of the wrapped cost; free ones are nullptr
  std::vector<int> free_index_;        // block j's index among the free ones, -1 if held
};

// term with the blocks in `held` held (term itself where none of its blocks is).
CostTerm hold_blocks(const CostTerm& term, const std::vector<const double*>& held);

}  // namespace switchdyn
