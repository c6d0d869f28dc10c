#pragma once
// The per-state latent transition p(z_t | z_{t-lags}, s_t = s) = N(mu_s, diag sd_s^2): the
// layout of one state's weight block and a scalar-generic evaluation (double or ceres::Jet).

#include <array>
#include <cmath>
#include <vector>

#include "ceres_model/model_config.h"

namespace switchdyn {

// Log standard deviations pass through limit * tanh(x / limit): near-identity in the normal
// range, and no variance can collapse to 0 or explode (numerical safety).
constexpr double kLogSdLimit = 7.0;

// Offsets into one state's flat weight block. Matrices are K x K, row-major, each followed by
// its K-vector bias where the layer has one.
class TransitionLayout {
 public:
  TransitionLayout(TransitionType type, int latent_dim, int num_lags);
  explicit TransitionLayout(const ModelConfig& config)
      : TransitionLayout(config.transition, config.latent_dim, static_cast<int>(config.lags.size())) {}

  TransitionType type() const { return type_; }
  int latent_dim() const { return k_; }
  int num_lags() const { return lags_; }
  int size() const { return size_; }

  int lag_hidden(int j) const { return lag_hidden_ + j * (k_ * k_ + k_); }  // FC_{s,l}: A_j, a_j
  int output() const { return output_; }                                    // FC_s: B, beta
  int log_sd_head() const { return log_sd_head_; }  // FC'_s: C, gamma (kLinear: gamma only)
  int linear(int j) const { return linear_ + j * k_ * k_; }                 // L_j
  int linear_bias() const { return linear_bias_; }                          // c
  int gate() const { return gate_; }                                        // G, g0
  int hidden_slope() const { return slopes_; }      // PReLU slope after FC_{s,l}
  int head_slope() const { return slopes_ + 1; }    // PReLU slope before FC'_s

 private:
  TransitionType type_;
  int k_, lags_;
  int lag_hidden_ = -1, output_ = -1, log_sd_head_ = -1, linear_ = -1, linear_bias_ = -1, gate_ = -1, slopes_ = -1;
  int size_ = 0;
};

namespace transition_detail {

// Scratch vector of K scalars: on the stack for the usual small K (Jets are large and
// zero-initialised, so a fixed worst-case array would dominate the cost), on the heap beyond.
template <typename T>
class Scratch {
 public:
  explicit Scratch(int size) {
    if (size > kInline) heap_.resize(size);
  }
  T* data() { return heap_.empty() ? inline_.data() : heap_.data(); }
  T& operator[](int i) { return data()[i]; }

 private:
  static constexpr int kInline = 16;
  std::array<T, kInline> inline_;
  std::vector<T> heap_;
};

template <typename T>
T prelu(const T& x, const T& slope) {
  return x > T(0) ? x : slope * x;
}

// out = M x (+ bias when add_bias), M K x K row-major at w, bias right after it.
template <typename T>
void affine(int k, const T* w, const T* x, bool add_bias, T* out) {
  for (int i = 0; i < k; ++i) {
    T sum = add_bias ? w[k * k + i] : T(0);
    for (int c = 0; c < k; ++c) sum += w[i * k + c] * x[c];
    out[i] = sum;
  }
}

}  // namespace transition_detail

template <typename T>
T soft_clamp_log_sd(const T& raw) {
  using std::tanh;
  return T(kLogSdLimit) * tanh(raw / T(kLogSdLimit));
}

// Mean and log sd of the transition of one state. lagged[j] points at z_{t - lags[j]}.
template <typename T>
void transition_moments(const TransitionLayout& layout, const T* w, const T* const* lagged, T* mean, T* log_sd) {
  using transition_detail::affine;
  using transition_detail::prelu;
  using transition_detail::Scratch;
  const int k = layout.latent_dim();
  Scratch<T> hidden(k), scratch(k);

  if (layout.type() == TransitionType::kLinear) {
    for (int i = 0; i < k; ++i) mean[i] = w[layout.linear_bias() + i];
    for (int j = 0; j < layout.num_lags(); ++j) {
      affine(k, w + layout.linear(j), lagged[j], false, scratch.data());
      for (int i = 0; i < k; ++i) mean[i] += scratch[i];
    }
    for (int i = 0; i < k; ++i) log_sd[i] = soft_clamp_log_sd(w[layout.log_sd_head() + i]);
    return;
  }

  // Table 1: hidden = sum over lags of PReLU(FC_{s,l} z_{t-l}); mean = FC_s(hidden).
  const T hidden_slope = w[layout.hidden_slope()];
  for (int i = 0; i < k; ++i) hidden[i] = T(0);
  for (int j = 0; j < layout.num_lags(); ++j) {
    affine(k, w + layout.lag_hidden(j), lagged[j], true, scratch.data());
    for (int i = 0; i < k; ++i) hidden[i] += prelu(scratch[i], hidden_slope);
  }
  affine(k, w + layout.output(), hidden.data(), true, mean);

  if (layout.type() == TransitionType::kGated) {
    // mean = (1 - g) * (sum_l L_l z_{t-l} + c) + g * MLP, g = sigmoid(G hidden + g0).
    Scratch<T> linear_part(k), gate(k);
    for (int i = 0; i < k; ++i) linear_part[i] = w[layout.linear_bias() + i];
    for (int j = 0; j < layout.num_lags(); ++j) {
      affine(k, w + layout.linear(j), lagged[j], false, scratch.data());
      for (int i = 0; i < k; ++i) linear_part[i] += scratch[i];
    }
    affine(k, w + layout.gate(), hidden.data(), true, gate.data());
    for (int i = 0; i < k; ++i) {
      using std::exp;
      const T g = T(1) / (T(1) + exp(-gate[i]));
      mean[i] = (T(1) - g) * linear_part[i] + g * mean[i];
    }
  }

  // log sd = FC'_s(PReLU(mean)).
  const T head_slope = w[layout.head_slope()];
  for (int i = 0; i < k; ++i) scratch[i] = prelu(mean[i], head_slope);
  affine(k, w + layout.log_sd_head(), scratch.data(), true, log_sd);
  for (int i = 0; i < k; ++i) log_sd[i] = soft_clamp_log_sd(log_sd[i]);
}

}  // namespace switchdyn
