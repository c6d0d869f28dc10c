#include "ceres_model/transition.h"

namespace switchdyn {

TransitionLayout::TransitionLayout(TransitionType type, int latent_dim, int num_lags)
    : type_(type), k_(latent_dim), lags_(num_lags) {
  const int square = k_ * k_;
  int next = 0;
  auto take = [&next](int n) {
    const int at = next;
    next += n;
    return at;
  };
  if (type_ == TransitionType::kLinear) {
    linear_ = take(lags_ * square);
    linear_bias_ = take(k_);
    log_sd_head_ = take(k_);
  } else {
    lag_hidden_ = take(lags_ * (square + k_));
    output_ = take(square + k_);
    log_sd_head_ = take(square + k_);
    if (type_ == TransitionType::kGated) {
      linear_ = take(lags_ * square);
      linear_bias_ = take(k_);
      gate_ = take(square + k_);
    }
    slopes_ = take(2);
  }
  size_ = next;
}

}  // namespace switchdyn
