#pragma once
// Categorical KL terms of the ELBO, one residual each: r = sqrt(2 w KL + floor), so that
// 0.5 r^2 = w KL + constant. q_t is held fixed inside a solve (it is updated in closed form
// between solves, eq. 7), so only the logits' parameters move.
//
// RecurrentStateKlCost, frame t >= 1 and previous state s' (eq. 2):
//   q_{t-1}(s') * beta * KL( q_t || softmax(Phi_{s'} z~_{t-1} + c_{s'}) ).
//   Parameter blocks: [m_{t-1}, ls_{t-1}, Phi_{s'} (S x K), c_{s'} (S)].
// StateKlCost, the same without z: the initial state (logits pi) or a non-recurrent switch.
//   Parameter blocks: [logits (S)].

#include <ceres/dynamic_autodiff_cost_function.h>

#include <cmath>
#include <vector>

#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/kl_terms.h"

namespace switchdyn {

// What a recurrent switching term reads besides its parameter blocks; q and weight are read at
// every evaluation (the rounds rewrite them in place).
struct RecurrentSwitchInputs {
  int num_states, latent_dim;
  const double* noise;   // eps_{t-1}, K values
  const double* q;       // q_t, S values
  const double* weight;  // q_{t-1}(s')
  double kl_weight;
};

// The cost written with Ceres' Jets: kept as the reference that RecurrentStateKlCost's
// analytic Jacobians are tested against (tests/core/cost_gradient_test.cc).
class RecurrentStateKlAutodiff {
 public:
  explicit RecurrentStateKlAutodiff(const RecurrentSwitchInputs& in) : in_(in) {}

  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    using std::exp;
    using std::sqrt;
    const T* mean = p[0];
    const T* log_sd = p[1];
    const T* phi = p[2];
    const T* bias = p[3];
    const int s = in_.num_states, k = in_.latent_dim;
    std::vector<T> z(k), logits(s);
    for (int i = 0; i < k; ++i) z[i] = mean[i] + exp(log_sd[i]) * in_.noise[i];
    for (int r = 0; r < s; ++r) {
      T sum = bias[r];
      for (int c = 0; c < k; ++c) sum += phi[r * k + c] * z[c];
      logits[r] = sum;
    }
    T kl = categorical_kl(s, in_.q, logits.data());
    if (kl < T(0)) kl = T(0);
    residual[0] = sqrt(T(2.0 * *in_.weight * in_.kl_weight) * kl + T(kCategoricalResidualFloor));
    return true;
  }

  static ceres::CostFunction* Create(int num_states, int latent_dim, const double* noise, const double* q,
                                     const double* weight, double kl_weight) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<RecurrentStateKlAutodiff, kAutodiffStride>(
        new RecurrentStateKlAutodiff({num_states, latent_dim, noise, q, weight, kl_weight}));
    cost->AddParameterBlock(latent_dim);
    cost->AddParameterBlock(latent_dim);
    cost->AddParameterBlock(num_states * latent_dim);
    cost->AddParameterBlock(num_states);
    cost->SetNumResiduals(1);
    return cost;
  }

 private:
  RecurrentSwitchInputs in_;
};

// The same cost with analytic Jacobians (a quarter of the autodiff cost at S = K = 2; it is
// evaluated for every frame and previous state in every variational iteration). With
// g = d KL / d logits = Q softmax(logits) - q (Q = sum of q) and r = sqrt(2 w beta KL + floor):
//   d r / d c = (w beta / r) g,  d r / d Phi_{rc} = (w beta / r) g_r z~_c,
//   d r / d m = (w beta / r) Phi^T g,  d r / d ls = d r / d m * e^{ls} eps.
class RecurrentStateKlCost : public ceres::CostFunction {
 public:
  explicit RecurrentStateKlCost(const RecurrentSwitchInputs& in);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  static ceres::CostFunction* Create(int num_states, int latent_dim, const double* noise, const double* q,
                                     const double* weight, double kl_weight) {
    return new RecurrentStateKlCost({num_states, latent_dim, noise, q, weight, kl_weight});
  }

 private:
  RecurrentSwitchInputs in_;
};

class StateKlCost {
 public:
  StateKlCost(int num_states, const double* q, const double* weight, double kl_weight)
      : s_(num_states), q_(q), weight_(weight), kl_weight_(kl_weight) {}

  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    using std::sqrt;
    T kl = categorical_kl(s_, q_, p[0]);
    if (kl < T(0)) kl = T(0);
    const double weight = weight_ ? *weight_ : 1.0;
    residual[0] = sqrt(T(2.0 * weight * kl_weight_) * kl + T(kCategoricalResidualFloor));
    return true;
  }

  // weight may be nullptr for a weight of 1 (the initial state).
  static ceres::CostFunction* Create(int num_states, const double* q, const double* weight, double kl_weight) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<StateKlCost, kAutodiffStride>(
        new StateKlCost(num_states, q, weight, kl_weight));
    cost->AddParameterBlock(num_states);
    cost->SetNumResiduals(1);
    return cost;
  }

 private:
  int s_;
  const double* q_;
  const double* weight_;
  double kl_weight_;
};

}  // namespace switchdyn
