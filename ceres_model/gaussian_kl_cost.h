#pragma once
// Gaussian KL terms of the ELBO as Ceres autodiff costs.
//
// TransitionKlCost (analytic Jacobians, the one fits use) and TransitionKlAutodiff (the same
// residuals through Ceres' Jets, kept as an independent check), for frame t >= max(lags) and
// state s:
//   q_t(s) * beta * KL( N(m_t, v_t) || N(mu_s(z~_{t-lags}), sd_s(z~_{t-lags})^2) ),
// with z~_{t-l} = m_{t-l} + e^{ls_{t-l}} eps_{t-l} the reparameterised samples of the round.
// Parameter blocks: [m_t, ls_t, (m_{t-l}, ls_{t-l}) for each lag l, transition weights of s].
//
// InitialLatentKlCost, for frame t < max(lags): beta * KL(N(m_t, v_t) || N(mu0_t, sd0_t^2)).
// Parameter blocks: [m_t, ls_t, initial prior of frame t (mean K, log sd K)].

#include <ceres/dynamic_autodiff_cost_function.h>

#include <array>
#include <vector>

#include "ceres_model/factored_weight_jacobian.h"
#include "ceres_model/kl_terms.h"
#include "ceres_model/transition.h"

namespace switchdyn {

constexpr int kAutodiffStride = 10;

class TransitionKlAutodiff {
 public:
  // lag_noise[j] points at eps_{t - lags[j]} (K values); state_weight at q_t(s). Both are read at
  // every evaluation: the fitting rounds rewrite them in place between solves.
  TransitionKlAutodiff(TransitionLayout layout, std::vector<const double*> lag_noise, const double* state_weight,
                       double kl_weight)
      : layout_(layout), lag_noise_(std::move(lag_noise)), state_weight_(state_weight), kl_weight_(kl_weight) {}

  template <typename T>
  bool operator()(T const* const* p, T* residuals) const {
    using std::exp;
    const int k = layout_.latent_dim();
    const int lags = layout_.num_lags();
    transition_detail::Scratch<T> samples(lags * k), mu(k), log_sd(k);
    std::array<const T*, 16> lagged_inline;
    std::vector<const T*> lagged_heap(lags > 16 ? lags : 0);
    const T** lagged = lags > 16 ? lagged_heap.data() : lagged_inline.data();
    for (int j = 0; j < lags; ++j) {
      const T* mean = p[2 + 2 * j];
      const T* log_sd = p[3 + 2 * j];
      for (int i = 0; i < k; ++i) samples[j * k + i] = mean[i] + exp(log_sd[i]) * lag_noise_[j][i];
      lagged[j] = samples.data() + j * k;
    }
    transition_moments(layout_, p[2 + 2 * lags], lagged, mu.data(), log_sd.data());
    gaussian_kl_residuals(k, p[0], p[1], mu.data(), log_sd.data(), *state_weight_ * kl_weight_, residuals);
    return true;
  }

  static ceres::CostFunction* Create(const TransitionLayout& layout, std::vector<const double*> lag_noise,
                                     const double* state_weight, double kl_weight) {
    const int k = layout.latent_dim();
    auto* cost = new ceres::DynamicAutoDiffCostFunction<TransitionKlAutodiff, kAutodiffStride>(
        new TransitionKlAutodiff(layout, std::move(lag_noise), state_weight, kl_weight));
    cost->AddParameterBlock(k);
    cost->AddParameterBlock(k);
    for (int j = 0; j < layout.num_lags(); ++j) {
      cost->AddParameterBlock(k);
      cost->AddParameterBlock(k);
    }
    cost->AddParameterBlock(layout.size());
    cost->SetNumResiduals(2 * k);
    return cost;
  }

 private:
  TransitionLayout layout_;
  std::vector<const double*> lag_noise_;
  const double* state_weight_;
  double kl_weight_;
};

class TransitionKlCost : public ceres::CostFunction {
 public:
  // With negligible_weight > 0, Evaluate returns zero residuals and Jacobians while
  // *state_weight is below it: the term is then worth less than its evaluation (see
  // kNegligibleStateWeight in the variational problems).
  TransitionKlCost(TransitionLayout layout, std::vector<const double*> lag_noise, const double* state_weight,
                   double kl_weight, double negligible_weight = 0.0);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // The residuals, and their Jacobian with respect to the weights (the last block) in factored
  // form: what the transition-weight solves multiply by (solvers/train/transition_weight_solver.h).
  bool EvaluateWithFactoredWeights(double const* const* parameters, double* residuals,
                                   FactoredWeightJacobian* by_weights) const;

 private:
  TransitionLayout layout_;
  std::vector<const double*> lag_noise_;
  const double* state_weight_;
  double kl_weight_;
  double negligible_weight_;
};

class InitialLatentKlCost {
 public:
  InitialLatentKlCost(int latent_dim, double kl_weight) : k_(latent_dim), kl_weight_(kl_weight) {}

  template <typename T>
  bool operator()(T const* const* p, T* residuals) const {
    gaussian_kl_residuals(k_, p[0], p[1], p[2], p[2] + k_, kl_weight_, residuals);
    return true;
  }

  static ceres::CostFunction* Create(int latent_dim, double kl_weight) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<InitialLatentKlCost, kAutodiffStride>(
        new InitialLatentKlCost(latent_dim, kl_weight));
    cost->AddParameterBlock(latent_dim);
    cost->AddParameterBlock(latent_dim);
    cost->AddParameterBlock(2 * latent_dim);
    cost->SetNumResiduals(2 * latent_dim);
    return cost;
  }

 private:
  int k_;
  double kl_weight_;
};

}  // namespace switchdyn
