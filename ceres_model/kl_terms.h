#pragma once
// KL divergences written as least-squares residuals, so that 0.5 * sum(r^2) equals the
// weighted divergence and Ceres can minimise the negative ELBO directly.

#include <cmath>

namespace switchdyn {

// g(a) = (e^a - 1 - a) / a^2, stable near a = 0 (where it tends to 1/2).
template <typename T>
T excess_ratio(const T& a) {
  using std::abs;
  using std::exp;
  if (abs(a) < T(1e-3)) return T(0.5) + a * (T(1.0 / 6) + a * (T(1.0 / 24) + a * T(1.0 / 120)));
  return (exp(a) - T(1) - a) / (a * a);
}

// f(a) = a sqrt(g(a)), so that f^2 = e^a - 1 - a, and its derivative (e^a - 1) / (2 f),
// by series near 0 where both numerator and denominator vanish.
inline double excess_root_derivative(double a) {
  if (std::abs(a) < 1e-3) {
    const double g = excess_ratio(a);
    const double g_prime = 1.0 / 6 + a * (1.0 / 12 + a / 40.0);
    return std::sqrt(g) + a * g_prime / (2 * std::sqrt(g));
  }
  return std::expm1(a) / (2 * a * std::sqrt(excess_ratio(a)));
}

// Residuals for w * KL(N(m, e^{2 ls}) || N(mu, e^{2 lsp})), 2K of them:
//   r_k     = sqrt(w) (m_k - mu_k) / sd_k                       -> 0.5 r^2 = w (m-mu)^2 / (2 sd^2)
//   r_{K+k} = sqrt(w) a sqrt(g(a)),  a = 2 (ls_k - lsp_k)        -> 0.5 r^2 = w (u - 1 - log u) / 2
// with u = v / sd^2 = e^a. The signed square root keeps the second residual smooth at u = 1.
template <typename T>
void gaussian_kl_residuals(int k, const T* m, const T* ls, const T* mu, const T* lsp, double weight, T* r) {
  using std::exp;
  using std::sqrt;
  const T root_weight = T(std::sqrt(weight));
  for (int i = 0; i < k; ++i) {
    r[i] = root_weight * (m[i] - mu[i]) * exp(-lsp[i]);
    const T a = T(2) * (ls[i] - lsp[i]);
    r[k + i] = root_weight * a * sqrt(excess_ratio(a));
  }
}

// Closed form of KL(N(m, e^{2 ls}) || N(mu, e^{2 lsp})) summed over K dimensions.
template <typename T>
T gaussian_kl(int k, const T* m, const T* ls, const T* mu, const T* lsp) {
  using std::exp;
  T sum = T(0);
  for (int i = 0; i < k; ++i) {
    const T ratio = exp(T(2) * (ls[i] - lsp[i]));
    const T diff = (m[i] - mu[i]) * exp(-lsp[i]);
    sum += T(0.5) * (diff * diff + ratio - T(1) - T(2) * (ls[i] - lsp[i]));
  }
  return sum;
}

// KL(q || softmax(logits)) over S states, by log-sum-exp. q is a fixed probability vector.
template <typename T>
T categorical_kl(int s, const double* q, const T* logits) {
  using std::exp;
  using std::log;
  T top = logits[0];
  for (int i = 1; i < s; ++i) top = logits[i] > top ? logits[i] : top;
  T sum_exp = T(0);
  for (int i = 0; i < s; ++i) sum_exp += exp(logits[i] - top);
  const T log_normaliser = top + log(sum_exp);
  T kl = T(0);
  for (int i = 0; i < s; ++i) {
    if (q[i] <= 0.0) continue;  // 0 log 0 = 0
    kl += T(q[i]) * (T(std::log(q[i])) - logits[i] + log_normaliser);
  }
  return kl;
}

// Keeps sqrt(2 w KL + floor) differentiable where KL reaches 0.
constexpr double kCategoricalResidualFloor = 1e-10;

}  // namespace switchdyn
