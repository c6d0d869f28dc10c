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
#include "solvers/train/banded_variational_solver.h"
#include "solvers/train/rounds.h"
#include "solvers/train/transition_weight_solver.h"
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

// Rejected steps a solve may take beyond its accepted ones (see solve_part).
constexpr int kExtraTries = 10;
// Generative problems of up to this many free weights take the exact step, their dense normal
// equations factored (Ceres' DENSE_NORMAL_CHOLESKY); larger ones conjugate gradients, for the
// transition weights in solve_transition_weights (see configure_generative_solver).
constexpr int kDenseGenerativeLimit = 128;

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
      : params_(params), terms_(terms), settings_(settings), options_(elbo_problem_options(settings)) {
    std::vector<long> frames;
    for (const SequenceTerms& t : terms) frames.push_back((t.end < 0 ? t.posterior->num_frames() : t.end) - t.first_free);
    const ProcessGroup* group = settings.processes;
    owner_ = group ? assign_to_ranks(frames, group->size()) : std::vector<int>(terms.size(), 0);
    rank_ = group ? group->rank() : 0;
    // Every rank lays out the same units (so that the radii of checkpoints line up), but only
    // this rank's sequences get a problem; the others' posteriors arrive by share_posteriors.
    for (size_t n = 0; n < terms_.size(); ++n) add_sequence(static_cast<int>(n));
    // The kept problems are independent of each other (each its own Ceres problem over its own
    // posterior, the generative blocks held): built in parallel.
    parallel_for(static_cast<int>(units_.size()), settings.num_threads, [&](int n) {
      Unit& unit = units_[n];
      if (unit.chunked < 0 && owner_[unit.sequence] == rank_) {
        unit.problem = std::make_unique<VariationalProblem>(params_, terms_[unit.sequence], options_);
      }
    });
    std::vector<long> own_frames;
    for (const Unit& unit : units_) own_frames.push_back(owner_[unit.sequence] == rank_ ? unit.end - unit.begin : 0);
    for (int n : biggest_first(own_frames)) {
      if (owner_[units_[n].sequence] == rank_) variational_order_.push_back(n);
    }
    variational_memory_.resize(units_.size());
    variational_times_.resize(units_.size());
    if (settings.train) {
      generative_ = std::make_unique<GenerativeProblems>(params, terms, options_);
      generative_memory_.resize(generative_->size());
      generative_times_.resize(generative_->size());
    }
  }
  // Each kept problem freed in parallel, as they were built; where no thread can be started
  // (a destructor must not throw: it may run while an exception unwinds), one after another.
  ~SplitSolver() {
    auto free_unit = [&](int n) {
      units_[n].banded.reset();
      units_[n].problem.reset();
    };
    try {
      parallel_for(static_cast<int>(units_.size()), settings_.num_threads, free_unit);
    } catch (...) {
      for (int n = 0; n < static_cast<int>(units_.size()); ++n) free_unit(n);
    }
  }
  SplitSolver(const SplitSolver&) = delete;
  SplitSolver& operator=(const SplitSolver&) = delete;

  // Short sequences keep their problem from round to round; a long one is solved as chunks of
  // kChunkFrames, each built for its solve and freed after it, so that what the solves hold
  // (Ceres' problem, Jacobian, normal equations and factor) grows with the chunk, not with the
  // recording. Chunks are exact block-coordinate steps (see VariationalProblem); neighbours
  // share frames through the lags, so the even chunks are solved first, then the odd ones:
  // the same steps whatever the thread count.
  void solve_variational() {
    parallel_for(static_cast<int>(chunked_.size()), settings_.num_threads, [&](int i) {
      if (owner_[chunked_[i].sequence] != rank_) return;
      chunked_[i].projections->update(params_->emission_matrix(), params_->emission_bias(), params_->obs_sd);
    });
    for (int parity = 0; parity < 2; ++parity) {
      std::vector<int> order;
      for (int n : variational_order_) {
        if (units_[n].parity == parity) order.push_back(n);
      }
      parallel_for(static_cast<int>(order.size()), settings_.num_threads, [&](int i) { solve_unit(order[i]); });
    }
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
      const TransitionWeightTerms* terms = generative_->transition_terms(n);
      if (terms && terms->size > kDenseGenerativeLimit) {
        double radius = generative_memory_[n].radius();
        solve_transition_weights(*terms, settings_.generative_iterations, kExtraTries, &radius, &generative_times_[n]);
        generative_memory_[n].set_radius(radius);
        return;
      }
      solve_part(&generative_->problem(n), settings_.generative_iterations, 1, &generative_memory_[n],
                 &generative_times_[n], true);
    });
    share_generative(owner);
  }

 private:
  // Frames of one variational solve beyond which a sequence is solved in chunks.
  static constexpr int kChunkFrames = 4096;

  // One variational solve: a short sequence's kept problem (on the rank that owns it), or a
  // chunk [begin, end) of a long one (problem null, built at each solve).
  struct Unit {
    int sequence = 0, begin = 0, end = 0, parity = 0;
    std::unique_ptr<VariationalProblem> problem;
    int chunked = -1;  // index into chunked_
    std::unique_ptr<BandedVariationalSolver> banded;  // null: not banded, solved by Ceres
    int banded_build = -1;                            // problem->builds() when `banded` was laid out
  };
  struct ChunkedSequence {
    int sequence = 0;
    std::unique_ptr<FrameProjections> projections;
  };

  void add_sequence(int n) {
    const SequenceTerms& t = terms_[n];
    const int end = t.end < 0 ? t.posterior->num_frames() : t.end;
    const bool own = owner_[n] == rank_;
    first_unit_.push_back(static_cast<int>(units_.size()));
    if (end - t.first_free <= kChunkFrames) {
      Unit unit;
      unit.sequence = n, unit.begin = t.first_free, unit.end = end;  // its problem: built by the constructor
      units_.push_back(std::move(unit));
      return;
    }
    chunked_.push_back({n, own ? std::make_unique<FrameProjections>(*t.data, params_->config.latent_dim) : nullptr});
    const int chunks = (end - t.first_free + kChunkFrames - 1) / kChunkFrames;
    for (int c = 0; c < chunks; ++c) {
      // Equal chunks, so that no chunk is a short remainder.
      const int begin = t.first_free + static_cast<int>(static_cast<long>(end - t.first_free) * c / chunks);
      const int stop = t.first_free + static_cast<int>(static_cast<long>(end - t.first_free) * (c + 1) / chunks);
      Unit unit;
      unit.sequence = n, unit.begin = begin, unit.end = stop, unit.parity = c % 2;
      unit.chunked = static_cast<int>(chunked_.size()) - 1;
      units_.push_back(std::move(unit));
    }
  }

  // A variational solve: the banded solver (banded_variational_solver.h) with q(z)'s blocks in
  // frame order, which couple within (max lag + 1) frames; Ceres where a problem is not banded.
  // A kept problem keeps its banded layout from round to round, until it is rebuilt.
  void solve_variational_problem(ceres::Problem* problem, int sequence, int n, int build = -1) {
    Unit& unit = units_[n];
    if (build < 0 || unit.banded_build != build) {
      const VariationalParams& q = *terms_[sequence].posterior;
      std::vector<double*> order;
      for (int t = 0; t < q.num_frames(); ++t) {
        order.push_back(const_cast<double*>(q.mean.row(t).data()));
        order.push_back(const_cast<double*>(q.log_sd.row(t).data()));
      }
      const int band = (params_->config.max_lag() + 1) * 2 * params_->config.latent_dim;
      unit.banded = BandedVariationalSolver::create(problem, order, band);
      unit.banded_build = build;
    }
    if (unit.banded) {
      double radius = variational_memory_[n].radius();
      unit.banded->solve(settings_.iterations, kExtraTries, &radius, &variational_times_[n]);
      variational_memory_[n].set_radius(radius);
      if (build < 0) unit.banded.reset();  // a chunk's problem is freed after its solve
      return;
    }
    solve_part(problem, settings_.iterations, 1, &variational_memory_[n], &variational_times_[n]);
  }

  void solve_unit(int n) {
    Unit& unit = units_[n];
    if (unit.problem) {
      unit.problem->refresh_emission();
      unit.problem->prepare_round();
      solve_variational_problem(&unit.problem->problem(), unit.sequence, n, unit.problem->builds());
      return;
    }
    const SequenceTerms& whole = terms_[unit.sequence];
    const int sequence_end = whole.end < 0 ? whole.posterior->num_frames() : whole.end;
    SequenceTerms chunk = whole;
    chunk.first_free = unit.begin;
    chunk.end = unit.end;
    VariationalProblem problem(params_, chunk, options_, *chunked_[unit.chunked].projections,
                               std::min(sequence_end, unit.end + params_->config.max_lag()));
    solve_variational_problem(&problem.problem(), unit.sequence, n);
  }

  // Across ranks: each sequence's q(z) (means and log sds, what its variational solves moved)
  // and the trust-region radii of its units, from the rank that solved it to every other. Every
  // rank then holds the posteriors a single process would, bit for bit, and q(s), the ELBO and
  // the rollbacks that follow run identically on each.
  void share_posteriors() {
    const ProcessGroup* group = settings_.processes;
    if (!group || group->size() <= 1) return;
    std::vector<double> radii(units_.size());
    for (size_t n = 0; n < units_.size(); ++n) radii[n] = variational_memory_[n].radius();
    share_by_owner(*group, owner_, [&](int n) {
      VariationalParams& q = *terms_[n].posterior;
      const int first = first_unit_[n];
      const int end = n + 1 < static_cast<int>(first_unit_.size()) ? first_unit_[n + 1] : static_cast<int>(units_.size());
      return std::vector<ValueSpan>{{q.mean.data(), q.mean.size()}, {q.log_sd.data(), q.log_sd.size()},
                                    {&radii[first], static_cast<long>(end - first)}};
    });
    for (size_t n = 0; n < units_.size(); ++n) variational_memory_[n].set_radius(radii[n]);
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
  ElboProblemOptions options_;
  std::vector<Unit> units_;               // every sequence's, in sequence order, on every rank
  std::vector<int> first_unit_;           // per sequence: its first unit
  std::vector<ChunkedSequence> chunked_;
  std::unique_ptr<GenerativeProblems> generative_;
  std::vector<int> variational_order_;    // this rank's units, the longest first
  std::vector<int> owner_;                // per sequence: the rank that solves its variational problem
  int rank_ = 0;
  std::vector<TrustRegionMemory> variational_memory_, generative_memory_;
  std::vector<SolveTimes> variational_times_, generative_times_;
};

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_ROUND_SOLVER_H_
