#include "plots/flow_field.h"

#include <algorithm>
#include <cmath>

#include "ceres_model/transition.h"
#include "datasets/errors.h"

namespace switchdyn {
namespace {

// Maps latents to the shown plane.
class Projection {
 public:
  Projection(const Model& model, bool data_space)
      : model_(model), data_space_(data_space), w_(model.params.emission_matrix()), b_(model.params.emission_bias()) {}

  Eigen::Vector2d operator()(const Eigen::VectorXd& z) const {
    if (!data_space_) return Eigen::Vector2d(z[0], z[1]);
    RowMatrix x(1, w_.rows());
    x.row(0) = (w_ * z + b_).transpose();
    const RowMatrix raw = model_.normalization.invert(x);
    return Eigen::Vector2d(raw(0, 0), raw(0, 1));
  }

 private:
  const Model& model_;
  bool data_space_;
  Eigen::MatrixXd w_;
  Eigen::VectorXd b_;
};

// mu_s given the history lagged[j] = z_{t+1-lags[j]}.
Eigen::VectorXd transition_mean(const Model& model, int s, const std::vector<Eigen::VectorXd>& history) {
  const int k = model.config().latent_dim;
  std::vector<const double*> lagged;
  for (const Eigen::VectorXd& z : history) lagged.push_back(z.data());
  Eigen::VectorXd mean(k), log_sd(k);
  transition_moments(model.params.layout(), model.params.transition[s].data(), lagged.data(), mean.data(), log_sd.data());
  return mean;
}

}  // namespace

FlowField compute_flow_field(const Model& model, const RowMatrix& latent_means, const FlowFieldOptions& options) {
  const ModelConfig& config = model.config();
  const int k = config.latent_dim, max_lag = config.max_lag();
  const long frames = latent_means.rows();
  if (latent_means.cols() != k) {
    throw InputError("latents have " + std::to_string(latent_means.cols()) + " dimensions, the model " + std::to_string(k));
  }
  if (frames < max_lag + 1) {
    throw InputError("the latent path has " + std::to_string(frames) + " frames; the flow needs more than the largest lag (" +
                     std::to_string(max_lag) + ")");
  }
  FlowField field;
  field.data_space = model.params.num_channels == 2;
  if (!field.data_space && k != 2) {
    throw InputError("a flow field is drawn for 2-D data or a 2-D latent space; this model has " +
                     std::to_string(model.params.num_channels) + " channels and K = " + std::to_string(k));
  }
  field.axis_names = field.data_space && model.columns.size() == 2 ? model.columns : std::vector<std::string>{"z0", "z1"};
  const Projection project(model, field.data_space);
  for (long t = 0; t < frames; ++t) field.data_path.push_back(project(latent_means.row(t).transpose()));

  // Grid over the latent range; in data space it is the image of that grid (W is 2 x 2).
  Eigen::VectorXd lo = latent_means.colwise().minCoeff().transpose(), hi = latent_means.colwise().maxCoeff().transpose();
  const Eigen::VectorXd pad = (hi - lo).cwiseMax(1e-6) * options.margin;
  lo -= pad;
  hi += pad;
  // History of the data frame t for predicting t + 1, shifted by `shift`.
  auto history_of = [&](long t, const Eigen::VectorXd& shift) {
    std::vector<Eigen::VectorXd> history;
    for (int lag : config.lags) history.push_back(latent_means.row(t + 1 - lag).transpose() + shift);
    return history;
  };
  const int n = std::max(2, options.grid);
  field.states.resize(config.num_states);
  for (int gi = 0; gi < n; ++gi) {
    for (int gj = 0; gj < n; ++gj) {
      Eigen::VectorXd g = lo;
      if (k >= 1) g[0] = lo[0] + (hi[0] - lo[0]) * gi / (n - 1.0);
      if (k >= 2) g[1] = lo[1] + (hi[1] - lo[1]) * gj / (n - 1.0);
      // Nearest frame with a full history (distance in the first two latent dimensions).
      long nearest = max_lag - 1;
      double best = INFINITY;
      for (long t = max_lag - 1; t < frames; ++t) {
        const double d = (latent_means.row(t).head(std::min(k, 2)).transpose() - g.head(std::min(k, 2))).squaredNorm();
        if (d < best) {
          best = d;
          nearest = t;
        }
      }
      // For K > 2 (latent plots need K = 2, so only data space) the other dimensions follow the
      // nearest frame.
      Eigen::VectorXd shift = Eigen::VectorXd::Zero(k);
      shift.head(std::min(k, 2)) = g.head(std::min(k, 2)) - latent_means.row(nearest).head(std::min(k, 2)).transpose();
      const std::vector<Eigen::VectorXd> history = history_of(nearest, shift);
      const Eigen::VectorXd now = latent_means.row(nearest).transpose() + shift;
      for (int s = 0; s < config.num_states; ++s) {
        field.states[s].from.push_back(project(now));
        field.states[s].to.push_back(project(transition_mean(model, s, history)));
      }
    }
  }
  // Roll-outs: z_{t+1} = mu_s(z_{t+1-lags}) from the data's history at evenly spaced frames.
  const int rollouts = std::max(0, options.num_rollouts);
  for (int r = 0; r < rollouts; ++r) {
    const long start = max_lag - 1 + static_cast<long>((frames - max_lag) * (r + 0.5) / rollouts);
    for (int s = 0; s < config.num_states; ++s) {
      std::vector<Eigen::VectorXd> path;
      for (long t = 0; t <= start; ++t) path.push_back(latent_means.row(t).transpose());
      std::vector<Eigen::Vector2d> shown{project(path.back())};
      for (int step = 0; step < options.rollout_steps; ++step) {
        std::vector<Eigen::VectorXd> history;
        for (int lag : config.lags) history.push_back(path[path.size() - lag]);
        path.push_back(transition_mean(model, s, history));
        if (!path.back().allFinite()) break;
        shown.push_back(project(path.back()));
      }
      field.states[s].rollouts.push_back(shown);
    }
  }
  return field;
}

}  // namespace switchdyn
