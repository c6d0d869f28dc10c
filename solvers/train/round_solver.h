// How one round's sub-problems are solved: Levenberg-Marquardt with the trust region carried
// from round to round, a budget of accepted steps, sparse normal Cholesky on the banded
// variational problems and a dense or conjugate-gradient step on the generative ones.
#ifndef SWITCHDYN_SOLVERS_TRAIN_ROUND_SOLVER_H_
#define SWITCHDYN_SOLVERS_TRAIN_ROUND_SOLVER_H_

#include <ceres/iteration_callback.h>
#include <ceres/problem.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "solvers/runtime/distributed.h"
#include "solvers/runtime/parallel.h"
#include "solvers/train/rounds.h"
#include "solvers/variational/elbo_problem.h"

namespace switchdyn {

// Carries the Levenberg-Marquardt trust region from one round's solve to the next: a fresh
// solve starts at a huge radius and would spend its few iterations rejecting steps. The radius
// carried is the one after the solve's last iteration (grown after an accepted step), not the
// last accepted step's: that smaller radius ends more fits early in poorer optima.
class TrustRegionMemory : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    radius_ = summary.trust_region_radius;
    return ceres::SOLVER_CONTINUE;
  }
  double radius() const { return radius_; }
  void set_radius(double radius) { radius_ = radius; }

 private:
  double radius_ = 1e4;  // Ceres' default initial radius
};

struct SolveMemory {
  TrustRegionMemory variational, generative;
};

// Up to `iterations` accepted Levenberg-Marquardt steps on *problem, from the radius *memory
// carried; the banded sparse Cholesky, or with `generative` the generative solves' linear
// solver. The solve's times are added to *times.
void solve_part(ceres::Problem* problem, int iterations, int num_threads, TrustRegionMemory* memory,
                SolveTimes* times, bool generative = false);
void solve_part(ceres::Problem* problem, const RoundSettings& settings, TrustRegionMemory* memory, SolveTimes* times);

// The problem options a round's settings ask for.
ElboProblemOptions elbo_problem_options(const RoundSettings& settings);

// The alternating rounds as independent problems (see VariationalProblem and
// GenerativeProblems): per-sequence variational solves, in parallel; then the closed-form
// emission and per-state transition and switching solves, in parallel.
class SplitSolver {
 public:
  SplitSolver(GenerativeParams* params, const std::vector<SequenceTerms>& terms, const RoundSettings& settings)
      : params_(params), terms_(terms), settings_(settings) {
    const ElboProblemOptions options = elbo_problem_options(settings);
    std::vector<long> frames;
    for (const SequenceTerms& t : terms) frames.push_back((t.end < 0 ? t.posterior->num_frames() : t.end) - t.first_free);
    const ProcessGroup* group = settings.processes;
    owner_ = group ? assign_to_ranks(frames, group->size()) : std::vector<int>(terms.size(), 0);
    const int rank = group ? group->rank() : 0;
    // Only this rank's sequences get a problem; the others' posteriors arrive by share_posteriors.
    std::vector<long> own_frames(terms.size(), 0);
    variational_.resize(terms.size());
    for (size_t n = 0; n < terms.size(); ++n) {
      if (owner_[n] != rank) continue;
      variational_[n] = std::make_unique<VariationalProblem>(params, terms[n], options);
      own_frames[n] = variational_[n]->num_frames();
    }
    for (int n : biggest_first(own_frames)) {
      if (variational_[n]) variational_order_.push_back(n);
    }
    variational_memory_.resize(variational_.size());
    variational_times_.resize(variational_.size());
    if (settings.train) {
      generative_ = std::make_unique<GenerativeProblems>(params, terms, options);
      generative_memory_.resize(generative_->size());
      generative_times_.resize(generative_->size());
    }
  }

  void solve_variational() {
    parallel_for(static_cast<int>(variational_order_.size()), settings_.num_threads, [&](int i) {
      const int n = variational_order_[i];
      variational_[n]->refresh_emission();
      variational_[n]->prepare_round();
      solve_part(&variational_[n]->problem(), settings_.iterations, 1, &variational_memory_[n], &variational_times_[n]);
    });
    share_posteriors();
  }

  // Per sequence: the rank that solves its variational problem (all 0 in one process).
  const std::vector<int>& owner() const { return owner_; }

  // Every solve's times so far (each sub-problem keeps its own: they are solved in parallel).
  SolverTimes times() const {
    SolverTimes out;
    for (const SolveTimes& t : variational_times_) out.variational += t;
    for (const SolveTimes& t : generative_times_) out.generative += t;
    return out;
  }

  // The trust-region radii of every sub-problem, for checkpoints.
  std::vector<double> radii() const {
    std::vector<double> out;
    for (const TrustRegionMemory& m : variational_memory_) out.push_back(m.radius());
    for (const TrustRegionMemory& m : generative_memory_) out.push_back(m.radius());
    return out;
  }
  // Restores radii(); false when the count does not match this problem's.
  bool set_radii(const std::vector<double>& radii, size_t offset) {
    if (radii.size() != offset + variational_memory_.size() + generative_memory_.size()) return false;
    for (TrustRegionMemory& m : variational_memory_) m.set_radius(radii[offset++]);
    for (TrustRegionMemory& m : generative_memory_) m.set_radius(radii[offset++]);
    return true;
  }

  void solve_generative(std::mt19937_64* rng) {
    solve_emission(terms_, params_);
    generative_->sample_transition_frames(rng);
    std::vector<long> blocks;
    for (int i = 0; i < generative_->size(); ++i) blocks.push_back(generative_->num_residual_blocks(i));
    const std::vector<int> order = biggest_first(blocks);
    const ProcessGroup* group = settings_.processes;
    std::vector<int> owner(blocks.size(), 0);
    if (group && group->size() > 1) {
      // A step's cost grows with residuals times weights (the transition networks' hundreds of
      // weights against the switching logits' few), not with residuals alone.
      std::vector<long> cost(blocks.size());
      for (size_t i = 0; i < blocks.size(); ++i) {
        long weights = 0;
        for (const ValueSpan& span : free_model_blocks(static_cast<int>(i))) weights += span.size;
        cost[i] = blocks[i] * std::max(weights, 1L);
      }
      owner = assign_to_ranks(cost, group->size());
    }
    const int rank = group ? group->rank() : 0;
    parallel_for(generative_->size(), settings_.num_threads, [&](int i) {
      const int n = order[i];
      if (owner[n] != rank) return;
      if (generative_->num_residual_blocks(n) == 0) return;  // a sampled state that holds no frame yet
      solve_part(&generative_->problem(n), settings_.generative_iterations, 1, &generative_memory_[n],
                 &generative_times_[n], true);
    });
    share_generative(owner);
  }

 private:
  // Across ranks: each sequence's q(z) (means and log sds, what its variational solve moved)
  // and its trust-region radius, from the rank that solved it to every other. Every rank then
  // holds the posteriors a single process would, bit for bit, and q(s), the ELBO and the
  // rollbacks that follow run identically on each.
  void share_posteriors() {
    const ProcessGroup* group = settings_.processes;
    if (!group || group->size() <= 1) return;
    std::vector<double> radii(terms_.size());
    for (size_t n = 0; n < terms_.size(); ++n) radii[n] = variational_memory_[n].radius();
    share_by_owner(*group, owner_, [&](int n) {
      VariationalParams& q = *terms_[n].posterior;
      return std::vector<ValueSpan>{{q.mean.data(), q.mean.size()}, {q.log_sd.data(), q.log_sd.size()}, {&radii[n], 1}};
    });
    for (size_t n = 0; n < terms_.size(); ++n) variational_memory_[n].set_radius(radii[n]);
  }

  // The model blocks that generative problem i moves (one state's transition weights, or one
  // previous state's switching parameters: disjoint between problems), in the model's fixed
  // order (Ceres lists a problem's blocks by address, which differs from rank to rank).
  std::vector<ValueSpan> free_model_blocks(int i) {
    ceres::Problem& problem = generative_->problem(i);
    std::vector<ValueSpan> spans;
    auto add = [&](std::vector<double>& block) {
      if (!block.empty() && problem.HasParameterBlock(block.data()) && !problem.IsParameterBlockConstant(block.data())) {
        spans.push_back({block.data(), static_cast<long>(block.size())});
      }
    };
    for (auto* blocks : {&params_->transition, &params_->switch_weights, &params_->switch_bias, &params_->initial_latent}) {
      for (std::vector<double>& block : *blocks) add(block);
    }
    add(params_->initial_state_logits);
    return spans;
  }

  // Likewise the generative solves: each problem's free blocks and radius, from the rank that
  // solved it.
  void share_generative(const std::vector<int>& owner) {
    const ProcessGroup* group = settings_.processes;
    if (!group || group->size() <= 1) return;
    std::vector<double> radii(generative_memory_.size());
    for (size_t i = 0; i < radii.size(); ++i) radii[i] = generative_memory_[i].radius();
    share_by_owner(*group, owner, [&](int i) {
      std::vector<ValueSpan> spans = free_model_blocks(i);
      spans.push_back({&radii[i], 1});
      return spans;
    });
    for (size_t i = 0; i < radii.size(); ++i) generative_memory_[i].set_radius(radii[i]);
  }

  GenerativeParams* params_;
  std::vector<SequenceTerms> terms_;
  RoundSettings settings_;
  std::vector<std::unique_ptr<VariationalProblem>> variational_;
  std::unique_ptr<GenerativeProblems> generative_;
  std::vector<int> variational_order_;  // this rank's sequences, the longest first
  std::vector<int> owner_;               // per sequence: the rank that solves its variational problem
  std::vector<TrustRegionMemory> variational_memory_, generative_memory_;
  std::vector<SolveTimes> variational_times_, generative_times_;
};

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_ROUND_SOLVER_H_
