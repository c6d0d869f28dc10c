#pragma once
// The latent size of a fit whose user gave none: as many dimensions as the principal components
// that carry most of the data's variance. A fixed default fits a pendulum (2 channels) and a
// 41-marker recording (123 channels) with the same K; this follows the data instead.

#include <string>
#include <vector>

#include "datasets/sequence.h"
#include "solvers/model/normalization.h"

namespace switchdyn {

struct LatentSizeRule {
  double variance_share = 0.95;  // the share of the variance the components must explain
  int min_dim = 2;               // at least the pendulum's two dimensions (angle, velocity)
  int max_dim = 10;              // the paper's largest K; beyond, fits get slow and rarely better
};

struct LatentSizeChoice {
  int latent_dim = 0;
  int components = 0;      // components needed for the share, before the bounds
  double explained = 0.0;  // share of the variance the first latent_dim components explain
  LatentSizeRule rule;
  std::string explanation() const;  // one line for the fit's output
};

// PCA of the training data as the fit normalises it (missing entries at their channel's mean):
// the smallest number of components whose eigenvalues sum to rule.variance_share of the total,
// clamped to [rule.min_dim, min(rule.max_dim, channels)]. The sequences must have the same
// channels (validate_training_data); std::invalid_argument otherwise.
LatentSizeChoice choose_latent_dim(const std::vector<Sequence>& sequences, NormalizationMode mode,
                                   const LatentSizeRule& rule = LatentSizeRule());

}  // namespace switchdyn
