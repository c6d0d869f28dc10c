#include "solvers/variational/elbo_problem.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Dense>

#include "ceres_model/categorical_kl_cost.h"
#include "ceres_model/finite_cost.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/gaussian_prior_cost.h"
#include "ceres_model/held_blocks_cost.h"
#include "ceres_model/reconstruction_cost.h"
#include "ceres_model/stacked_cost.h"
#include "ceres_model/transition.h"

namespace switchdyn {

namespace {

// Frames whose switching terms share one residual block in a generative switching solve.
constexpr int kSwitchStackFrames = 256;

// q_t(s) * KL(q(z_t) || p(z_t | z~_{t-lags}, s)) for frame t >= max(lags), weighed by *weight
// (q_t(s) itself, or a sampled frame's share of it).
CostTerm transition_term(GenerativeParams* params, const SequenceTerms& terms, int t, int state, const double* weight,
                     double kl_weight, double negligible_weight = 0.0) {
  VariationalParams& q = *terms.posterior;
  std::vector<const double*> lag_noise;
  std::vector<double*> blocks = {q.mean.row(t).data(), q.log_sd.row(t).data()};
  for (int lag : params->config.lags) {
    lag_noise.push_back(terms.noise->row(t - lag).data());
    blocks.push_back(q.mean.row(t - lag).data());
    blocks.push_back(q.log_sd.row(t - lag).data());
  }
  blocks.push_back(params->transition[state].data());
  return {new TransitionKlCost(params->layout(), lag_noise, weight, kl_weight, negligible_weight), blocks};
}

// The Gaussian KL terms of frame t: the initial-latent prior for t < max(lags), else one
// TransitionKlCost per state whose q_t(s) is at least min_state_weight, each zero while its
// q_t(s) is below negligible_weight.
std::vector<CostTerm> latent_kl_terms(GenerativeParams* params, const SequenceTerms& terms, int t, double kl_weight,
                                  double min_state_weight = 0.0, double negligible_weight = 0.0) {
  const ModelConfig& config = params->config;
  VariationalParams& q = *terms.posterior;
  if (t < config.max_lag()) {
    return {{InitialLatentKlCost::Create(config.latent_dim, kl_weight),
             {q.mean.row(t).data(), q.log_sd.row(t).data(), params->initial_latent[t].data()}}};
  }
  std::vector<CostTerm> out;
  for (int s = 0; s < config.num_states; ++s) {
    if (q.state_prob(t, s) < min_state_weight) continue;
    out.push_back(transition_term(params, terms, t, s, &q.state_prob(t, s), kl_weight, negligible_weight));
  }
  return out;
}

// q_{t-1}(from) * KL(q(s_t | s_{t-1} = from) || p(s_t | s_{t-1} = from, z~_{t-1})) for frame t >= 1,
// recurrent switching (q(s_t | from) = q(s_t) under the filtered posterior).
CostTerm recurrent_state_kl_term(GenerativeParams* params, const SequenceTerms& terms, int t, int from,
                                 const double* weight, double kl_weight) {
  VariationalParams& q = *terms.posterior;
  return {RecurrentStateKlCost::Create(params->config.num_states, params->config.latent_dim,
                                       terms.noise->row(t - 1).data(), q.state_given_previous(t, from), weight, kl_weight),
          {q.mean.row(t - 1).data(), q.log_sd.row(t - 1).data(), params->switch_weights[from].data(),
           params->switch_bias[from].data()}};
}

void add_term(ceres::Problem* problem, const CostTerm& term) {
  problem->AddResidualBlock(reject_non_finite(term.cost), nullptr, term.blocks);
}

// q_{t-1}(from) * KL(q(s_t) || p(s_t | s_{t-1} = from, ...)) for frame t >= 1 under either
// switching: recurrent on z~_{t-1}, or the plain Markov logits (switch_bias) alone.
CostTerm switch_kl_term(GenerativeParams* params, const SequenceTerms& terms, int t, int from, double kl_weight) {
  VariationalParams& q = *terms.posterior;
  const double* weight = &q.state_prob(t - 1, from);
  if (params->config.switching == SwitchType::kRecurrent) {
    return recurrent_state_kl_term(params, terms, t, from, weight, kl_weight);
  }
  return {StateKlCost::Create(params->config.num_states, q.state_given_previous(t, from), weight, kl_weight),
          {params->switch_bias[from].data()}};
}

void add_latent_kl_terms(ceres::Problem* problem, GenerativeParams* params, const SequenceTerms& terms, int t,
                         double kl_weight) {
  for (const CostTerm& term : latent_kl_terms(params, terms, t, kl_weight)) add_term(problem, term);
}

}  // namespace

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
    problem_->AddResidualBlock(reject_non_finite(new ReconstructionCost(x, n, k, noise, &params_->obs_sd)), nullptr,
                               params_->emission[g].data(), q.mean.row(t).data(), q.log_sd.row(t).data());
  }
}

void ElboProblem::add_latent_kl(const SequenceTerms& terms, int t) {
  add_latent_kl_terms(problem_.get(), params_, terms, t, options_.kl_weight);
}

void ElboProblem::add_state_kl(const SequenceTerms& terms, int t) {
  const ModelConfig& config = params_->config;
  if (config.num_states == 1) return;  // q(s) = p(s) = 1: the categorical KL is identically 0
  VariationalParams& q = *terms.posterior;
  const int s = config.num_states;
  if (t == 0) {
    problem_->AddResidualBlock(reject_non_finite(StateKlCost::Create(s, &q.state_prob(0, 0), nullptr, options_.kl_weight)),
                                  nullptr,
                               params_->initial_state_logits.data());
    return;
  }
  for (int from = 0; from < s; ++from) add_term(problem_.get(), switch_kl_term(params_, terms, t, from, options_.kl_weight));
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

namespace switchdyn {
namespace {

ceres::Problem::Options unowned_problem_options() {
  ceres::Problem::Options options;
  options.enable_fast_removal = false;
  return options;
}

int frames_end(const SequenceTerms& terms) { return terms.end < 0 ? terms.posterior->num_frames() : terms.end; }

}  // namespace

VariationalProblem::VariationalProblem(GenerativeParams* params, const SequenceTerms& terms,
                                       const ElboProblemOptions& options)
    : params_(params), terms_(terms), options_(options), end_(frames_end(terms)), coupled_end_(end_),
      own_projections_(std::make_unique<FrameProjections>(*terms.data, params->config.latent_dim)),
      projections_(own_projections_.get()) {
  refresh_emission();
  build();
}

VariationalProblem::VariationalProblem(GenerativeParams* params, const SequenceTerms& terms,
                                       const ElboProblemOptions& options, const FrameProjections& projections,
                                       int coupled_end)
    : params_(params), terms_(terms), options_(options), end_(frames_end(terms)),
      coupled_end_(std::max(end_, coupled_end)), projections_(&projections) {
  build();
}

void VariationalProblem::prepare_round() {
  if (options_.min_state_weight > 0.0) build();
}

void VariationalProblem::build() {
  ++builds_;
  problem_ = std::make_unique<ceres::Problem>(unowned_problem_options());
  const int k = params_->config.latent_dim;
  const SequenceTerms& terms = terms_;
  VariationalParams& q = *terms.posterior;
  for (int t = terms.first_free; t < end_; ++t) {
    double* mean = q.mean.row(t).data();
    double* log_sd = q.log_sd.row(t).data();
    if (!terms.data->row(t).array().isNaN().all()) {
      const double* noise = options_.sampled_reconstruction ? terms.noise->row(t).data() : nullptr;
      problem_->AddResidualBlock(reject_non_finite(new FrameReconstructionCost(*projections_, t, k, noise)), nullptr,
                                 mean, log_sd);
    }
    add_kl_terms(t);
  }
  // A chunk's coupling to the frames after it (held below).
  for (int t = end_; t < coupled_end_; ++t) add_kl_terms(t);
  // Everything but this sequence's free frames is held.
  std::set<const double*> free_blocks;
  for (int t = terms.first_free; t < end_; ++t) {
    free_blocks.insert(q.mean.row(t).data());
    free_blocks.insert(q.log_sd.row(t).data());
  }
  std::vector<double*> blocks;
  problem_->GetParameterBlocks(&blocks);
  for (double* block : blocks) {
    if (!free_blocks.count(block)) problem_->SetParameterBlockConstant(block);
  }
}

void VariationalProblem::add_kl_terms(int t) {
  const ModelConfig& config = params_->config;
  const int s = config.num_states;
  VariationalParams& q = *terms_.posterior;
  const double min_weight = options_.min_state_weight;
  // A frame's per-state terms read the same latent blocks: one stacked residual block each
  // (see StackedCost).
  const std::vector<CostTerm> latent_terms =
      latent_kl_terms(params_, terms_, t, options_.kl_weight, min_weight, kNegligibleStateWeight);
  if (!latent_terms.empty()) add_term(problem_.get(), stack_terms(latent_terms));
  // Only the recurrent switch depends on z; the other categorical terms are constant here.
  if (s > 1 && t > 0 && config.switching == SwitchType::kRecurrent) {
    std::vector<CostTerm> switch_terms;
    for (int from = 0; from < s; ++from) {
      if (q.state_prob(t - 1, from) < min_weight) continue;
      switch_terms.push_back(
          recurrent_state_kl_term(params_, terms_, t, from, &q.state_prob(t - 1, from), options_.kl_weight));
    }
    if (!switch_terms.empty()) add_term(problem_.get(), stack_terms(switch_terms));
  }
}

void VariationalProblem::refresh_emission() {
  if (own_projections_) {
    own_projections_->update(params_->emission_matrix(), params_->emission_bias(), params_->obs_sd);
  }
}

GenerativeProblems::GenerativeProblems(GenerativeParams* params, const std::vector<SequenceTerms>& sequences,
                                       const ElboProblemOptions& options)
    : params_(params), options_(options), sequences_(sequences) {
  const ModelConfig& config = params_->config;
  const int k = config.latent_dim, s = config.num_states;
  for (const SequenceTerms& terms : sequences_) {
    for (int t = std::max(terms.first_free, config.max_lag()); t < frames_end(terms); ++t) {
      transition_frames_.push_back({&terms, t});
    }
  }
  // Transition weights of each state: that state's KL terms, q_t(s) KL(q(z_t) || p(z_t | s)).
  transition_problem_.assign(s, -1);
  sampled_weights_.resize(s);
  transition_terms_.resize(s);
  for (int state = 0; state < s; ++state) {
    add_problem();
    if (transition_frames_.empty()) continue;  // a sequence too short for any transition term
    transition_problem_[state] = static_cast<int>(problems_.size()) - 1;
    // Sampled problems are filled by sample_transition_frames before each solve; the others
    // are thinned now too, so that they are usable before the first round.
    if (!samples_frames()) thin_transition_frames(state, 0.5);
  }
  // Switching parameters of each previous state s': q_{t-1}(s') KL(q_t || p(s_t | s', z_{t-1})).
  // q(z) is held here, so each term reads its frame's blocks as data and kSwitchStackFrames
  // frames' terms share one residual block: the problem holds no Ceres block per frame (what
  // made its memory grow with the recording).
  for (int from = 0; s > 1 && from < s; ++from) {
    ceres::Problem* problem = add_problem();
    for (const SequenceTerms& terms : sequences) {
      const VariationalParams& q = *terms.posterior;
      std::vector<CostTerm> stack;
      for (int t = std::max(terms.first_free, 1); t < frames_end(terms); ++t) {
        const std::vector<const double*> held = {q.mean.row(t - 1).data(), q.log_sd.row(t - 1).data()};
        stack.push_back(hold_blocks(switch_kl_term(params_, terms, t, from, options_.kl_weight), held));
        if (static_cast<int>(stack.size()) == kSwitchStackFrames || t + 1 == frames_end(terms)) {
          add_term(problem, stack_terms(stack));
          stack.clear();
        }
      }
    }
  }
  // Priors of the sequence starts.
  if (options_.learn_initial_priors) {
    ceres::Problem* problem = add_problem();
    for (const SequenceTerms& terms : sequences) {
      VariationalParams& q = *terms.posterior;
      for (int t = terms.first_free; t < std::min(config.max_lag(), frames_end(terms)); ++t) {
        problem->AddResidualBlock(reject_non_finite(InitialLatentKlCost::Create(k, options_.kl_weight)), nullptr,
                                  q.mean.row(t).data(),
                                  q.log_sd.row(t).data(), params_->initial_latent[t].data());
      }
      if (s > 1 && terms.first_free == 0) {
        problem->AddResidualBlock(reject_non_finite(StateKlCost::Create(s, &q.state_prob(0, 0), nullptr, options_.kl_weight)),
                                  nullptr,
                                  params_->initial_state_logits.data());
      }
      hold_variational(problem, terms);
    }
    if (problem->NumResidualBlocks() == 0) problems_.pop_back();
  }
  // Drop problems without a free block (e.g. a sequence too short for any transition term),
  // but not the sampled transition problems, empty until their first draw.
  std::vector<std::unique_ptr<ceres::Problem>> kept;
  std::vector<int> new_index(problems_.size(), -1);
  for (size_t i = 0; i < problems_.size(); ++i) {
    const bool transition = i < transition_problem_.size() && !transition_frames_.empty();
    if (problems_[i]->NumResidualBlocks() == 0 && !transition) continue;
    new_index[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(problems_[i]));
  }
  problems_ = std::move(kept);
  for (int& index : transition_problem_) index = index < 0 ? -1 : new_index[index];
}

// Only where the sample is at most half the frames: a sample nearly as large as the data saves
// little time and adds its noise (docs/design_measurements.md).
bool GenerativeProblems::samples_frames() const {
  return options_.transition_frames > 0 &&
         static_cast<long>(transition_frames_.size()) > 2L * options_.transition_frames;
}

void GenerativeProblems::add_transition_term(ceres::Problem* problem, const FrameRef& frame, int state,
                                             const double* weight, TransitionWeightTerms* terms) {
  const CostTerm term = transition_term(params_, *frame.terms, frame.t, state, weight, options_.kl_weight);
  terms->costs.push_back(static_cast<const TransitionKlCost*>(term.cost));
  terms->blocks.emplace_back(term.blocks.begin(), term.blocks.end());
  add_term(problem, term);
}

const TransitionWeightTerms* GenerativeProblems::transition_terms(int i) const {
  for (size_t state = 0; state < transition_problem_.size(); ++state) {
    if (transition_problem_[state] == i) return &transition_terms_[state];
  }
  return nullptr;
}

void GenerativeProblems::replace_transition_problem(int state, std::unique_ptr<ceres::Problem> problem,
                                                    TransitionWeightTerms terms, std::vector<double> weights) {
  terms.weights = params_->transition[state].data();
  terms.size = static_cast<int>(params_->transition[state].size());
  problems_[transition_problem_[state]] = std::move(problem);  // the old costs go before their weights
  sampled_weights_[state] = std::move(weights);
  transition_terms_[state] = std::move(terms);
}

void GenerativeProblems::sample_transition_frames(std::mt19937_64* rng) {
  const int budget = options_.transition_frames;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int state = 0; state < static_cast<int>(transition_problem_.size()); ++state) {
    // Thinning takes the midpoint offset, not a draw: the noise stream of every fit on small
    // data stays what it was before thinning, and the light frames' share is within a step.
    if (!samples_frames()) {
      if (transition_problem_[state] >= 0) thin_transition_frames(state, 0.5);
      continue;
    }
    const double u = uniform(*rng);  // drawn for every state, so the stream does not depend on q
    if (transition_problem_[state] < 0) continue;
    auto weight_of = [&](const FrameRef& f) { return f.terms->posterior->state_prob(f.t, state); };
    double total = 0.0;
    for (const FrameRef& f : transition_frames_) total += weight_of(f);
    if (!(total > 0.0)) continue;  // the state holds no frame: keep last round's problem
    // Systematic sampling: the points (u + i) * total / budget on the cumulative weights; a
    // frame hit c times gets weight c * total / budget (frames heavier than the step are kept
    // with their exact weight in expectation and little variance).
    const double step = total / budget;
    std::vector<std::pair<int, int>> hits;  // (frame, count)
    double cumulative = 0.0, next = u * step;
    for (int i = 0; i < static_cast<int>(transition_frames_.size()); ++i) {
      cumulative += weight_of(transition_frames_[i]);
      int count = 0;
      while (next < cumulative) {
        ++count;
        next += step;
      }
      if (count > 0) hits.push_back({i, count});
    }
    std::vector<double> weights;
    weights.reserve(hits.size());  // the costs point into it: no reallocation below
    auto problem = std::make_unique<ceres::Problem>(unowned_problem_options());
    TransitionWeightTerms terms;
    for (const auto& [frame, count] : hits) {
      weights.push_back(count * step);
      add_transition_term(problem.get(), transition_frames_[frame], state, &weights.back(), &terms);
    }
    for (const SequenceTerms& sequence : sequences_) hold_variational(problem.get(), sequence);
    add_transition_prior(problem.get(), state, &terms);
    replace_transition_problem(state, std::move(problem), std::move(terms), std::move(weights));
  }
}

// Frames where q_t(s) >= kThinningWeight keep their exact term; the lighter ones, whose
// Gauss-Newton rows cost as much as a heavy frame's for almost no share of the objective (with
// near one-hot q(s), most of a state's frames), are drawn by systematic sampling with the step
// kThinningWeight from the offset u, each drawn frame weighted kThinningWeight: the drawn
// frames' total weight is within one step of the light frames' own (unbiased over a uniform u).
void GenerativeProblems::thin_transition_frames(int state, double u) {
  std::vector<std::pair<int, double>> kept;  // (frame, weight)
  double cumulative = 0.0, next = u * kThinningWeight;
  for (int i = 0; i < static_cast<int>(transition_frames_.size()); ++i) {
    const FrameRef& f = transition_frames_[i];
    const double weight = f.terms->posterior->state_prob(f.t, state);
    if (weight >= kThinningWeight) {
      kept.push_back({i, weight});
      continue;
    }
    cumulative += weight;
    if (next < cumulative) {  // weight < step: at most one hit
      kept.push_back({i, kThinningWeight});
      next += kThinningWeight;
    }
  }
  std::vector<double> weights;
  weights.reserve(kept.size());  // the costs point into it: no reallocation below
  auto problem = std::make_unique<ceres::Problem>(unowned_problem_options());
  TransitionWeightTerms terms;
  for (const auto& [frame, weight] : kept) {
    weights.push_back(weight);
    add_transition_term(problem.get(), transition_frames_[frame], state, &weights.back(), &terms);
  }
  for (const SequenceTerms& sequence : sequences_) hold_variational(problem.get(), sequence);
  add_transition_prior(problem.get(), state, &terms);
  replace_transition_problem(state, std::move(problem), std::move(terms), std::move(weights));
}

void GenerativeProblems::add_transition_prior(ceres::Problem* problem, int state, TransitionWeightTerms* terms) {
  if (!(options_.transition_prior_sd > 0.0)) return;
  auto* prior = new GaussianPriorCost(&options_.transition_prior_centre, options_.transition_prior_sd);
  terms->prior = prior;
  problem->AddResidualBlock(prior, nullptr, params_->transition[state].data());
}

ceres::Problem* GenerativeProblems::add_problem() {
  problems_.push_back(std::make_unique<ceres::Problem>(unowned_problem_options()));
  return problems_.back().get();
}

void GenerativeProblems::hold_variational(ceres::Problem* problem, const SequenceTerms& terms) {
  VariationalParams& q = *terms.posterior;
  for (int t = 0; t < q.num_frames(); ++t) {
    for (double* block : {q.mean.row(t).data(), q.log_sd.row(t).data()}) {
      if (problem->HasParameterBlock(block)) problem->SetParameterBlockConstant(block);
    }
  }
}

void solve_emission(const std::vector<SequenceTerms>& sequences, GenerativeParams* params) {
  const int k = params->config.latent_dim, d = params->num_channels, p = k + 1;
  // Sufficient statistics: one Gram matrix for the channels observed in every frame that
  // has terms, and per-channel ones for the others.
  Eigen::MatrixXd gram_all = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd cross = Eigen::MatrixXd::Zero(p, d);
  std::vector<Eigen::MatrixXd> gram_missing(d);  // gram of channel c minus its missing frames
  std::vector<bool> has_missing(d, false);
  Eigen::VectorXd f(p);
  for (const SequenceTerms& terms : sequences) {
    const VariationalParams& q = *terms.posterior;
    const RowMatrix& x = *terms.data;
    for (int t = terms.first_free; t < frames_end(terms); ++t) {
      f.head(k) = q.mean.row(t).transpose();
      f(k) = 1.0;
      Eigen::MatrixXd frame_gram = f * f.transpose();
      frame_gram.diagonal().head(k) += (2.0 * q.log_sd.row(t).array()).exp().matrix().transpose();
      gram_all += frame_gram;
      for (int c = 0; c < d; ++c) {
        const double v = x(t, c);
        if (std::isnan(v)) {
          if (!has_missing[c]) gram_missing[c] = Eigen::MatrixXd::Zero(p, p), has_missing[c] = true;
          gram_missing[c] += frame_gram;
        } else {
          cross.col(c) += v * f;
        }
      }
    }
  }
  Eigen::MatrixXd w = params->emission_matrix();
  Eigen::VectorXd b = params->emission_bias();
  auto solve_channel = [&](const Eigen::MatrixXd& gram, int c) {
    Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-12 * gram.diagonal().maxCoeff()).all()) {
      return;  // too few observed frames to determine the channel: keep its weights
    }
    const Eigen::VectorXd beta = ldlt.solve(cross.col(c));
    w.row(c) = beta.head(k).transpose();
    b(c) = beta(k);
  };
  Eigen::LDLT<Eigen::MatrixXd> ldlt_all(gram_all);
  const bool all_ok = ldlt_all.info() == Eigen::Success &&
                      (ldlt_all.vectorD().array() > 1e-12 * gram_all.diagonal().maxCoeff()).all();
  for (int c = 0; c < d; ++c) {
    if (has_missing[c]) {
      solve_channel(gram_all - gram_missing[c], c);
    } else if (all_ok) {
      const Eigen::VectorXd beta = ldlt_all.solve(cross.col(c));
      w.row(c) = beta.head(k).transpose();
      b(c) = beta(k);
    }
  }
  params->set_emission(w, b);
}

}  // namespace switchdyn
