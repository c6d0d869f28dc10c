#include "ceres_model/parameters.h"

#include <algorithm>

#include "ceres_model/transition.h"

namespace switchdyn {

TransitionLayout GenerativeParams::layout() const { return TransitionLayout(config); }

GenerativeParams GenerativeParams::zeros(const ModelConfig& config, int num_channels) {
  GenerativeParams p;
  p.config = config;
  p.num_channels = num_channels;
  const int k = config.latent_dim, s = config.num_states;
  for (int begin = 0; begin < num_channels; begin += config.emission_group_size) {
    p.group_begin.push_back(begin);
    const int n = std::min(config.emission_group_size, num_channels - begin);
    p.emission.emplace_back(n * k + n, 0.0);
  }
  p.group_begin.push_back(num_channels);
  const int transition_size = TransitionLayout(config).size();
  p.transition.assign(s, std::vector<double>(transition_size, 0.0));
  p.switch_weights.assign(s, std::vector<double>(s * k, 0.0));
  p.switch_bias.assign(s, std::vector<double>(s, 0.0));
  p.initial_state_logits.assign(s, 0.0);
  p.initial_latent.assign(config.max_lag(), std::vector<double>(2 * k, 0.0));
  return p;
}

Eigen::MatrixXd GenerativeParams::emission_matrix() const {
  const int k = config.latent_dim;
  Eigen::MatrixXd w(num_channels, k);
  for (int g = 0; g < num_groups(); ++g) {
    for (int r = 0; r < group_size(g); ++r) {
      for (int c = 0; c < k; ++c) w(group_begin[g] + r, c) = emission[g][r * k + c];
    }
  }
  return w;
}

Eigen::VectorXd GenerativeParams::emission_bias() const {
  const int k = config.latent_dim;
  Eigen::VectorXd b(num_channels);
  for (int g = 0; g < num_groups(); ++g) {
    for (int r = 0; r < group_size(g); ++r) b(group_begin[g] + r) = emission[g][group_size(g) * k + r];
  }
  return b;
}

void GenerativeParams::set_emission(const Eigen::MatrixXd& w, const Eigen::VectorXd& b) {
  const int k = config.latent_dim;
  for (int g = 0; g < num_groups(); ++g) {
    const int n = group_size(g);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < k; ++c) emission[g][r * k + c] = w(group_begin[g] + r, c);
      emission[g][n * k + r] = b(group_begin[g] + r);
    }
  }
}

}  // namespace switchdyn
