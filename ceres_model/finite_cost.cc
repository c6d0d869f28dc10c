#include "ceres_model/finite_cost.h"

#include <cmath>

namespace switchdyn {

RejectNonFinite::RejectNonFinite(ceres::CostFunction* cost) : cost_(cost) {
  set_num_residuals(cost_->num_residuals());
  *mutable_parameter_block_sizes() = cost_->parameter_block_sizes();
}

bool RejectNonFinite::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (!cost_->Evaluate(parameters, residuals, jacobians)) return false;
  for (int i = 0; i < num_residuals(); ++i) {
    if (!std::isfinite(residuals[i])) return false;
  }
  return true;
}

ceres::CostFunction* reject_non_finite(ceres::CostFunction* cost) { return new RejectNonFinite(cost); }

}  // namespace switchdyn
