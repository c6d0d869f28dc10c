#pragma once
// Several cost functions over overlapping parameter blocks evaluated as one residual block:
// their residuals stacked in order, each part's Jacobians scattered into the rows it owns of
// the union's blocks (zero where a part does not read a block). The objective and its
// Jacobian are those of the parts as separate residual blocks; what changes is Ceres' work per
// block: one residual block and one set of J^T J products instead of one per part. The
// variational problems stack a frame's per-state transition terms (which read the same latent
// blocks): with K = 2 each part's blocks are 2-4 rows, and Ceres' per-block and per-product
// overhead, not the flops, was the cost.

#include <ceres/cost_function.h>

#include <memory>
#include <vector>

namespace switchdyn {

struct CostTerm {
  ceres::CostFunction* cost;
  std::vector<double*> blocks;
};

class StackedCost : public ceres::CostFunction {
 public:
  // Takes ownership of every part's cost; `union_blocks` receives the parameter blocks of the
  // stacked cost (the parts' blocks in order of first appearance).
  StackedCost(const std::vector<CostTerm>& parts, std::vector<double*>* union_blocks);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::vector<std::unique_ptr<ceres::CostFunction>> parts_;
  std::vector<std::vector<int>> block_of_;  // part i's j-th block is the union's block_of_[i][j]
  std::vector<int> row_of_;                 // first stacked residual of part i
};

// One term as it is, several stacked into one.
CostTerm stack_terms(const std::vector<CostTerm>& terms);

}  // namespace switchdyn
