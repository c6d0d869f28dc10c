#include "solvers/elbo_problem.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "ceres_model/categorical_kl_cost.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/reconstruction_cost.h"

namespace switchdyn {

ElboProblem::ElboProblem(GenerativeParams* params, const std::vector<SequenceTerms>& sequences,
                         const ElboProblemOptions& options)
    : params_(params), options_(options) {
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  for (const SequenceTerms& terms : sequences) add_sequence(terms);

  std::vector<double*> candidates;
  for (auto& block : params_->emission) candidates.push_back(block.data());
  for (auto& block : params_->transition) candidates.push_back(block.data());
  for (auto& block : params_->switch_weights) candidates.push_back(block.data());
  for (auto& block : params_->switch_bias) candidates.push_back(block.data());
  std::vector<double*> initial_priors = {params_->initial_state_logits.data()};
  for (auto& block : params_->initial_latent) initial_priors.push_back(block.data());
  if (options_.learn_initial_priors) candidates.insert(candidates.end(), initial_priors.begin(), initial_priors.end());
  for (double* block : candidates) {
    if (problem_->HasParameterBlock(block)) generative_blocks_.push_back(block);
  }
  if (!options_.learn_initial_priors) {
    for (double* block : initial_priors) {
      if (problem_->HasParameterBlock(block)) problem_->SetParameterBlockConstant(block);
    }
  }
}

void ElboProblem::add_sequence(const SequenceTerms& terms) {
  VariationalParams& q = *terms.posterior;
  const int end = terms.end < 0 ? q.num_frames() : terms.end;
  for (int t = terms.first_free; t < end; ++t) {
    add_reconstruction(terms, t);
    add_latent_kl(terms, t);
    add_state_kl(terms, t);
  }
  // Context frames before first_free are referenced by lagged terms but never move.
  const int context_begin = std::max(0, terms.first_free - params_->config.max_lag());
  for (int t = context_begin; t < terms.first_free; ++t) {
    for (double* block : {q.mean.row(t).data(), q.log_sd.row(t).data()}) {
      if (problem_->HasParameterBlock(block)) problem_->SetParameterBlockConstant(block);
    }
  }
  for (int t = terms.first_free; t < end; ++t) {
    variational_blocks_.push_back(q.mean.row(t).data());
    variational_blocks_.push_back(q.log_sd.row(t).data());
  }
}

void ElboProblem::add_reconstruction(const SequenceTerms& terms, int t) {
  const int k = params_->config.latent_dim;
  VariationalParams& q = *terms.posterior;
  const double* noise = options_.sampled_reconstruction ? terms.noise->row(t).data() : nullptr;
  for (int g = 0; g < params_->num_groups(); ++g) {
    const double* x = terms.data->row(t).data() + params_->group_begin[g];
    const int n = params_->group_size(g);
    if (std::all_of(x, x + n, [](double v) { return std::isnan(v); })) continue;
    problem_->AddResidualBlock(new ReconstructionCost(x, n, k, noise, &params_->obs_sd), nullptr,
                               params_->emission[g].data(), q.mean.row(t).data(), q.log_sd.row(t).data());
  }
}

void ElboProblem::add_latent_kl(const SequenceTerms& terms, int t) {
  const ModelConfig& config = params_->config;
  VariationalParams& q = *terms.posterior;
  double* mean = q.mean.row(t).data();
  double* log_sd = q.log_sd.row(t).data();
  if (t < config.max_lag()) {
    problem_->AddResidualBlock(InitialLatentKlCost::Create(config.latent_dim, options_.kl_weight), nullptr, mean, log_sd,
                               params_->initial_latent[t].data());
    return;
  }
  const TransitionLayout layout = params_->layout();
  std::vector<const double*> lag_noise;
  std::vector<double*> blocks = {mean, log_sd};
  for (int lag : config.lags) {
    lag_noise.push_back(terms.noise->row(t - lag).data());
    blocks.push_back(q.mean.row(t - lag).data());
    blocks.push_back(q.log_sd.row(t - lag).data());
  }
  for (int s = 0; s < config.num_states; ++s) {
    std::vector<double*> state_blocks = blocks;
    state_blocks.push_back(params_->transition[s].data());
    problem_->AddResidualBlock(new TransitionKlCost(layout, lag_noise, &q.state_prob(t, s), options_.kl_weight), nullptr,
                               state_blocks);
  }
}

void ElboProblem::add_state_kl(const SequenceTerms& terms, int t) {
  const ModelConfig& config = params_->config;
  if (config.num_states == 1) return;  // q(s) = p(s) = 1: the categorical KL is identically 0
  VariationalParams& q = *terms.posterior;
  const int s = config.num_states;
  if (t == 0) {
    problem_->AddResidualBlock(StateKlCost::Create(s, &q.state_prob(0, 0), nullptr, options_.kl_weight), nullptr,
                               params_->initial_state_logits.data());
    return;
  }
  for (int from = 0; from < s; ++from) {
    const double* weight = &q.state_prob(t - 1, from);
    if (config.switching == SwitchType::kRecurrent) {
      problem_->AddResidualBlock(RecurrentStateKlCost::Create(s, config.latent_dim, terms.noise->row(t - 1).data(),
                                                              &q.state_prob(t, 0), weight, options_.kl_weight),
                                 nullptr, q.mean.row(t - 1).data(), q.log_sd.row(t - 1).data(),
                                 params_->switch_weights[from].data(), params_->switch_bias[from].data());
    } else {
      problem_->AddResidualBlock(StateKlCost::Create(s, &q.state_prob(t, 0), weight, options_.kl_weight), nullptr,
                                 params_->switch_bias[from].data());
    }
  }
}

void ElboProblem::set_constant(const std::vector<double*>& blocks, bool constant) {
  for (double* block : blocks) {
    if (constant) {
      problem_->SetParameterBlockConstant(block);
    } else {
      problem_->SetParameterBlockVariable(block);
    }
  }
}

void ElboProblem::hold_generative(bool constant) { set_constant(generative_blocks_, constant); }
void ElboProblem::hold_variational(bool constant) { set_constant(variational_blocks_, constant); }

int ElboProblem::num_generative_parameters() const {
  int n = 0;
  for (double* block : generative_blocks_) n += problem_->ParameterBlockSize(block);
  return n;
}

int ElboProblem::num_variational_parameters() const {
  int n = 0;
  for (double* block : variational_blocks_) n += problem_->ParameterBlockSize(block);
  return n;
}

}  // namespace switchdyn
