#include "solvers/train/latent_size.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace switchdyn {

std::string LatentSizeChoice::explanation() const {
  char bound[40] = "";
  if (components < latent_dim) std::snprintf(bound, sizeof bound, ", at least %d", rule.min_dim);
  if (components > latent_dim) std::snprintf(bound, sizeof bound, ", at most %d", latent_dim);
  char line[240];
  std::snprintf(line, sizeof line,
                "K=%d from the data: %d principal component%s explain%s %.0f%% of the variance%s (the first %d: %.1f%%; "
                "--latent K to choose)",
                latent_dim, components, components == 1 ? "" : "s", components == 1 ? "s" : "", 100.0 * rule.variance_share,
                bound, latent_dim, 100.0 * explained);
  return line;
}

LatentSizeChoice choose_latent_dim(const std::vector<Sequence>& sequences, NormalizationMode mode,
                                   const LatentSizeRule& rule) {
  std::vector<const RowMatrix*> raw;
  for (const Sequence& s : sequences) raw.push_back(&s.values);
  const Normalization normalization = Normalization::compute(raw, mode);
  const int d = sequences.empty() ? 0 : sequences.front().num_channels();
  for (const Sequence& s : sequences) {
    if (s.num_channels() != d) {
      throw std::invalid_argument("choose_latent_dim: sequences of " + std::to_string(d) + " and " +
                                  std::to_string(s.num_channels()) + " channels (validate_training_data first)");
    }
  }
  Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(d, d);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  long frames = 0;
  for (const Sequence& s : sequences) {
    RowMatrix x = normalization.apply(s.values);
    x = x.unaryExpr([](double v) { return std::isnan(v) ? 0.0 : v; });
    scatter.noalias() += x.transpose() * x;
    sum += x.colwise().sum().transpose();
    frames += x.rows();
  }
  LatentSizeChoice choice;
  choice.rule = rule;
  const int upper = std::max(1, std::min(rule.max_dim, d));
  if (frames == 0 || d == 0) {
    choice.latent_dim = std::min(rule.min_dim, upper);
    return choice;
  }
  const Eigen::VectorXd mean = sum / static_cast<double>(frames);
  const Eigen::MatrixXd covariance = scatter / static_cast<double>(frames) - mean * mean.transpose();
  Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(covariance, Eigen::EigenvaluesOnly).eigenvalues();
  eigenvalues = eigenvalues.cwiseMax(0.0).reverse().eval();  // largest first
  const double total = eigenvalues.sum();
  double running = 0.0;
  choice.components = d;
  for (int i = 0; i < d; ++i) {
    running += eigenvalues(i);
    if (total > 0.0 && running >= rule.variance_share * total) {
      choice.components = i + 1;
      break;
    }
  }
  choice.latent_dim = std::clamp(choice.components, std::min(rule.min_dim, upper), upper);
  choice.explained = total > 0.0 ? eigenvalues.head(choice.latent_dim).sum() / total : 1.0;
  return choice;
}

}  // namespace switchdyn
