#pragma once
// A cost whose evaluation fails (returns false) when a residual is not finite. A trial step
// can take a posterior log sd far enough (past ~350) that exp overflows; Ceres rejects such a
// step either way, but when the cost function returns true with an infinite residual it also
// logs a dump of the whole block (a hundred lines per evaluation on CMU golf fits). Returning
// false takes Ceres' quiet path for the same rejection.

#include <ceres/cost_function.h>

#include <memory>

namespace switchdyn {

class RejectNonFinite : public ceres::CostFunction {
 public:
  explicit RejectNonFinite(ceres::CostFunction* cost);  // takes ownership
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
};

// `cost` wrapped in a RejectNonFinite.
ceres::CostFunction* reject_non_finite(ceres::CostFunction* cost);

}  // namespace switchdyn
