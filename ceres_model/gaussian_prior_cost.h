#pragma once
// A Gaussian prior N(centre, sd^2 I) on one parameter block, as the residuals
// r_i = (w_i - centre_i) / sd, so that 0.5 sum r^2 = ||w - centre||^2 / (2 sd^2). The centre is
// read at each evaluation (its owner may move it between solves).

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

namespace switchdyn {

class GaussianPriorCost : public ceres::CostFunction {
 public:
  GaussianPriorCost(const std::vector<double>* centre, double sd) : centre_(centre), inverse_sd_(1.0 / sd) {
    set_num_residuals(static_cast<int>(centre_->size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(centre_->size()));
  }

  // The Jacobian's diagonal, 1 / sd.
  double inverse_sd() const { return inverse_sd_; }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const long n = static_cast<long>(centre_->size());
    for (long i = 0; i < n; ++i) residuals[i] = (parameters[0][i] - (*centre_)[i]) * inverse_sd_;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[0], n, n);
      j.setZero();
      j.diagonal().setConstant(inverse_sd_);
    }
    return true;
  }

 private:
  const std::vector<double>* centre_;
  double inverse_sd_;
};

}  // namespace switchdyn
