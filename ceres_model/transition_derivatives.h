#pragma once
// The transition's mean and log sd with their exact Jacobians with respect to the lagged
// latents and to the state's weights: the chain rule through Table 1's network (and the gated
// and linear variants), written out so that TransitionKlCost does not need wide Jets.

#include <Eigen/Core>
#include <vector>

#include "ceres_model/factored_weight_jacobian.h"
#include "ceres_model/transition.h"

namespace switchdyn {

struct TransitionDerivatives {
  Eigen::VectorXd mean, log_sd;                  // K
  std::vector<Eigen::MatrixXd> mean_by_input;    // per lag j: d mean / d z_{t - lags[j]}, K x K
  std::vector<Eigen::MatrixXd> log_sd_by_input;  // per lag j: d log sd / d z_{t - lags[j]}, K x K
  Eigen::MatrixXd mean_by_weights;               // K x layout.size()
  Eigen::MatrixXd log_sd_by_weights;             // K x layout.size()
};

// lagged[j] points at z_{t - lags[j]}. Jacobians are filled only when asked for; with
// `factored`, also d [mean; log sd] / d weights there, in factored form (2K outputs).
void transition_with_derivatives(const TransitionLayout& layout, const double* weights, const double* const* lagged,
                                 bool want_inputs, bool want_weights, TransitionDerivatives* out,
                                 FactoredWeightJacobian* factored = nullptr);

}  // namespace switchdyn
