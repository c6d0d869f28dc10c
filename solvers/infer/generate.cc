#include "solvers/infer/generate.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "ceres_model/transition.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {
namespace {

// Latent rows of the path so far: context followed by generated steps.
class PathBuffer {
 public:
  PathBuffer(const RowMatrix& context, int steps) : rows_(context.rows() + steps, context.cols()), filled_(context.rows()) {
    rows_.topRows(context.rows()) = context;
  }
  // Pointers to z_{t - lags[j]} for the next row to be written.
  std::vector<const double*> lagged(const std::vector<int>& lags) const {
    std::vector<const double*> out;
    for (int lag : lags) out.push_back(rows_.row(filled_ - lag).data());
    return out;
  }
  const double* last() const { return rows_.row(filled_ - 1).data(); }
  void push(const Eigen::VectorXd& z) { rows_.row(filled_++) = z.transpose(); }
  RowMatrix generated(int steps) const { return rows_.bottomRows(steps); }

 private:
  RowMatrix rows_;
  long filled_;
};

Eigen::VectorXd one_hot(int state, int num_states) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(num_states);
  v(state) = 1.0;
  return v;
}

void mean_path(const GenerativeParams& params, const RowMatrix& context, Eigen::VectorXd weights, const GenerateOptions& o,
               GeneratedPaths* out) {
  const ModelConfig& c = params.config;
  const int k = c.latent_dim;
  PathBuffer path(context, o.steps);
  Eigen::VectorXd mu(k), log_sd(k), z(k);
  for (int step = 0; step < o.steps; ++step) {
    weights = o.fixed_state >= 0 ? one_hot(o.fixed_state, c.num_states)
                                 : Eigen::VectorXd((weights.transpose() * switch_probabilities(params, path.last())).transpose());
    const std::vector<const double*> lagged = path.lagged(c.lags);
    z.setZero();
    for (int s = 0; s < c.num_states; ++s) {
      if (weights(s) == 0.0) continue;
      transition_moments(params.layout(), params.transition[s].data(), lagged.data(), mu.data(), log_sd.data());
      z += weights(s) * mu;
    }
    Eigen::Index best;
    weights.maxCoeff(&best);
    out->mean_states.push_back(static_cast<int>(best));
    path.push(z);
  }
  out->mean_latents = path.generated(o.steps);
}

void sampled_path(const GenerativeParams& params, const RowMatrix& context, const Eigen::VectorXd& last_state_prob,
                  const GenerateOptions& o, std::mt19937_64* rng, RowMatrix* latents, std::vector<int>* states) {
  const ModelConfig& c = params.config;
  const int k = c.latent_dim;
  PathBuffer path(context, o.steps);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::discrete_distribution<int> initial(last_state_prob.data(), last_state_prob.data() + last_state_prob.size());
  int state = initial(*rng);
  Eigen::VectorXd mu(k), log_sd(k);
  for (int step = 0; step < o.steps; ++step) {
    if (o.fixed_state >= 0) {
      state = o.fixed_state;
    } else {
      const Eigen::VectorXd p = switch_probabilities(params, path.last()).row(state).transpose();
      std::discrete_distribution<int> next(p.data(), p.data() + p.size());
      state = next(*rng);
    }
    const std::vector<const double*> lagged = path.lagged(c.lags);
    transition_moments(params.layout(), params.transition[state].data(), lagged.data(), mu.data(), log_sd.data());
    Eigen::VectorXd z(k);
    for (int i = 0; i < k; ++i) z(i) = mu(i) + std::exp(log_sd(i)) * normal(*rng);
    states->push_back(state);
    path.push(z);
  }
  *latents = path.generated(o.steps);
}

}  // namespace

GeneratedPaths roll_dynamics(const GenerativeParams& params, const RowMatrix& context, const Eigen::VectorXd& last_state_prob,
                             const GenerateOptions& options) {
  const ModelConfig& c = params.config;
  if (context.rows() < c.max_lag()) {
    throw std::invalid_argument("roll_dynamics: the context has " + std::to_string(context.rows()) +
                                " frames, the lags need " + std::to_string(c.max_lag()));
  }
  if (options.fixed_state >= c.num_states) {
    throw std::invalid_argument("roll_dynamics: state " + std::to_string(options.fixed_state) + " of a model with " +
                                std::to_string(c.num_states) + " states");
  }
  GeneratedPaths out;
  mean_path(params, context, last_state_prob, options, &out);
  std::mt19937_64 rng(options.seed);
  for (int i = 0; i < options.samples; ++i) {
    RowMatrix latents;
    std::vector<int> states;
    sampled_path(params, context, last_state_prob, options, &rng, &latents, &states);
    out.sample_latents.push_back(std::move(latents));
    out.sample_states.push_back(std::move(states));
  }
  return out;
}

RowMatrix latents_to_frames(const GenerativeParams& params, const RowMatrix& latents) {
  return (latents * params.emission_matrix().transpose()).rowwise() + params.emission_bias().transpose();
}

Forecast forecast_from(const GenerativeParams& params, const RowMatrix& context, const Eigen::VectorXd& last_state_prob,
                       int steps, int samples, uint64_t seed) {
  GenerateOptions o;
  o.steps = steps;
  o.samples = std::max(samples, 2);
  o.seed = seed;
  const GeneratedPaths paths = roll_dynamics(params, context, last_state_prob, o);
  const int d = params.num_channels, s = params.config.num_states;
  Forecast f;
  RowMatrix sum = RowMatrix::Zero(steps, d), sum_sq = RowMatrix::Zero(steps, d);
  Eigen::MatrixXi counts = Eigen::MatrixXi::Zero(steps, s);
  for (size_t i = 0; i < paths.sample_latents.size(); ++i) {
    const RowMatrix frames = latents_to_frames(params, paths.sample_latents[i]);
    sum += frames;
    sum_sq += frames.cwiseAbs2();
    for (int t = 0; t < steps; ++t) counts(t, paths.sample_states[i][t]) += 1;
  }
  const double n = static_cast<double>(paths.sample_latents.size());
  f.mean = sum / n;
  const RowMatrix variance = (sum_sq / n - f.mean.cwiseAbs2()).cwiseMax(0.0) * (n / (n - 1));
  f.sd = (variance.array() + params.obs_sd * params.obs_sd).sqrt().matrix();
  for (int t = 0; t < steps; ++t) {
    Eigen::Index best;
    counts.row(t).maxCoeff(&best);
    f.states.push_back(static_cast<int>(best));
  }
  return f;
}

void carry_forecast_residual(const Eigen::RowVectorXd& last_frame, const Eigen::RowVectorXd& last_reconstruction,
                             const Eigen::VectorXd& carry_sd, Forecast* forecast) {
  RowMatrix& mean = forecast->mean;
  RowMatrix& sd = forecast->sd;
  const bool drift = carry_sd.size() == mean.cols();
  for (long c = 0; c < mean.cols(); ++c) {
    if (std::isnan(last_frame(c))) continue;
    mean.col(c).array() += last_frame(c) - last_reconstruction(c);
    if (!drift) continue;
    for (long h = 0; h < sd.rows(); ++h) {
      sd(h, c) = std::sqrt(sd(h, c) * sd(h, c) + static_cast<double>(h + 1) * carry_sd(c) * carry_sd(c));
    }
  }
}

}  // namespace switchdyn
