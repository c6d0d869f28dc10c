#include "solvers/train/fit.h"

// The round loop, the pre-fits, the stop rules and the numerical safety of fitting and
// inference. (The measurements behind this file's constants: docs/design_measurements.md,
// "solvers/train/fit.cc".)

#include <ceres/solver.h>
#include <ceres/version.h>

#include <algorithm>
#include <memory>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <sstream>

#include "datasets/errors.h"
#include "solvers/train/checkpoint.h"
#include "solvers/variational/elbo_problem.h"
#include "solvers/train/initialize.h"
#include "solvers/runtime/parallel.h"
#include "solvers/infer/predict.h"
#include "solvers/variational/state_posterior.h"
#include "solvers/train/validated_rounds.h"
#include "solvers/model/value_range.h"

#ifndef SWITCHDYN_VERSION
#define SWITCHDYN_VERSION "unknown"
#endif

namespace switchdyn {

std::string library_version() { return SWITCHDYN_VERSION; }

std::string to_string(Prefit prefit) {
  switch (prefit) {
    case Prefit::kNone: return "none";
    case Prefit::kOneState: return "one-state";
    case Prefit::kLinear: return "linear";
  }
  return "?";
}

int default_prefit_rounds(Prefit prefit) { return prefit == Prefit::kLinear ? 8 : 15; }

Prefit parse_prefit(const std::string& text) {
  for (Prefit p : {Prefit::kNone, Prefit::kOneState, Prefit::kLinear}) {
    if (text == to_string(p)) return p;
  }
  throw InputError("--prefit: expected none, one-state or linear, got '" + text + "'");
}

std::string to_string(StopRule rule) { return rule == StopRule::kValidation ? "validation" : "elbo"; }

StopRule parse_stop_rule(const std::string& text) {
  if (text == "elbo") return StopRule::kElbo;
  if (text == "validation") return StopRule::kValidation;
  throw InputError("--stop: expected elbo or validation, got '" + text + "'");
}

std::string to_string(SolveStrategy strategy) { return strategy == SolveStrategy::kJoint ? "joint" : "alternating"; }

SolveStrategy parse_solve_strategy(const std::string& text) {
  if (text == "alternating") return SolveStrategy::kAlternating;
  if (text == "joint") return SolveStrategy::kJoint;
  throw InputError("--strategy: expected alternating or joint, got '" + text + "'");
}

std::string to_string(StateSource source) { return source == StateSource::kData ? "data" : "dynamics"; }

StateSource parse_state_source(const std::string& text) {
  if (text == "data") return StateSource::kData;
  if (text == "dynamics") return StateSource::kDynamics;
  throw InputError("--states-from: expected data or dynamics, got '" + text + "'");
}

std::string FitOptions::describe() const {
  std::ostringstream out;
  out << "max_rounds=" << max_rounds << " min_rounds=" << min_rounds << " iterations_per_round=" << iterations_per_round
      << " convergence_window=" << convergence_window << " elbo_tolerance=" << elbo_tolerance
      << " kl_weight=" << kl_weight << " sampled_reconstruction=" << sampled_reconstruction
      << " learn_initial_priors=" << learn_initial_priors << " min_obs_sd=" << min_obs_sd << " strategy=" << to_string(strategy)
      << " normalize=" << to_string(normalization) << " generative_iterations=" << generative_iterations
      << " state_warmup_rounds=" << state_warmup_rounds << " initial_state_confidence=" << initial_state_confidence
      << " transition_frames=" << transition_frames << " min_state_weight=" << min_state_weight << " state_prior_sd=" << state_prior_sd
      << " state_posterior=" << to_string(state_posterior)
      << " threads=" << num_threads << " seed=" << seed;
  if (initialization != InitializationMethod::kPca) out << " init=" << to_string(initialization);
  out << " prefit=" << to_string(prefit) << " prefit_rounds=" << prefit_rounds_used();
  if (stop != StopRule::kElbo) out << " stop=" << to_string(stop);
  if (states_from != StateSource::kData) out << " states_from=" << to_string(states_from);
  if (segment_duration > 0) out << " segment_duration=" << segment_duration;
  return out.str();
}

SolveTimes& SolveTimes::operator+=(const SolveTimes& other) {
  solves += other.solves;
  iterations += other.iterations;
  total += other.total;
  linear_solver += other.linear_solver;
  jacobian_evaluation += other.jacobian_evaluation;
  residual_evaluation += other.residual_evaluation;
  return *this;
}

SolverTimes& SolverTimes::operator+=(const SolverTimes& other) {
  variational += other.variational;
  generative += other.generative;
  joint += other.joint;
  return *this;
}

std::string FitReport::BriefReport() const {
  std::ostringstream out;
  const char* ending = numerical_failure      ? "stopped (non-finite ELBO)"
                       : !validation.empty() ? "stopped at the rounds chosen on held-out ends"
                       : converged           ? "converged"
                                             : "stopped at max rounds";
  out << ending << " after " << rounds << " rounds in " << seconds << " s; " << final_terms.brief();
  if (!validation.empty()) {
    out << "; fit proper's rounds chosen by held-out one-step NRMSE %:";
    for (const ValidationCheck& c : validation) out << " " << c.rounds << ":" << c.nrmse;
    out << " -> " << validated_rounds;
  }
  return out.str();
}

namespace {

using Clock = std::chrono::steady_clock;

struct RoundSettings {
  int max_rounds, min_rounds, iterations, window;
  double tolerance, kl_weight;
  bool sampled_reconstruction;
  bool learn_initial_priors;
  bool train;  // false: generative blocks held constant (inference)
  SolveStrategy strategy;
  int num_threads;
  double min_obs_sd;
  std::function<void(int, const ElboTerms&, double)> on_round;
  std::function<void(int, const GenerativeParams&)> on_model = nullptr;  // FitOptions::on_model (own round numbers)
  int generative_iterations = 1;  // accepted Ceres steps of each transition/switching solve
  int state_warmup_rounds = 0;    // first rounds of a fit that keep the initial q(s)
  int transition_frames = 0;      // frames sampled per state for the transition solves (0: all)
  double min_state_weight = 0.0;  // variational terms of states with less q(s) are left out
  std::vector<double> transition_prior_centre = {};  // ElboProblemOptions::transition_prior_centre
  double transition_prior_sd = 0.0;
  // ELBO per entry of the round before this run's first (its pre-fit's last): what the collapse
  // guard compares that round with. NaN: none.
  double elbo_before = std::nan("");
  StatePosterior state_posterior = kDefaultStatePosterior;
  // Checkpoints (training only): save receives the state after a round (its model holds only
  // the parameters), every checkpoint_every rounds and when *interrupt is set.
  std::function<void(const FitCheckpoint&)> save_checkpoint = nullptr;
  int checkpoint_every = 0;
  // Rounds and seconds of the fit before this run's (its pre-fit): checkpoints and on_round go
  // by the fit's round numbers.
  int round_offset = 0;
  double seconds_offset = 0.0;
  const volatile std::sig_atomic_t* interrupt = nullptr;
  const FitCheckpoint* resume = nullptr;
};

struct RangeOfFrames {
  int first_free, end;
};

void update_observation_noise(const std::vector<const RowMatrix*>& data, const std::vector<VariationalParams>& q,
                              double floor, GenerativeParams* params) {
  const Eigen::MatrixXd w = params->emission_matrix();
  const Eigen::VectorXd b = params->emission_bias();
  double sum = 0.0;
  long count = 0;
  for (size_t n = 0; n < data.size(); ++n) {
    const RowMatrix recon = (q[n].mean * w.transpose()).rowwise() + b.transpose();
    const RowMatrix spread = (2.0 * q[n].log_sd.array()).exp().matrix() * w.array().square().matrix().transpose();
    for (long t = 0; t < data[n]->rows(); ++t) {
      for (int c = 0; c < params->num_channels; ++c) {
        const double x = (*data[n])(t, c);
        if (std::isnan(x)) continue;
        sum += (x - recon(t, c)) * (x - recon(t, c)) + spread(t, c);
        ++count;
      }
    }
  }
  params->obs_sd = std::max(std::sqrt(sum / std::max<long>(count, 1)), floor);
}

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

// Ends a solve after a number of accepted steps: the round's budget is steps taken, and a
// rejected step (after which Ceres shrinks the radius and re-solves with the same Jacobian)
// does not use it up, so a round whose first tries overshoot still moves.
class StopAfterAcceptedSteps : public ceres::IterationCallback {
 public:
  explicit StopAfterAcceptedSteps(int steps) : steps_(steps) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && summary.step_is_successful) ++accepted_;
    return accepted_ >= steps_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  int steps_, accepted_ = 0;
};

struct SolveMemory {
  TrustRegionMemory variational, generative;
};

// Sum of the sizes of the parameter blocks a solve of problem may move.
int free_parameters(const ceres::Problem& problem) {
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  int n = 0;
  for (double* block : blocks) {
    if (!problem.IsParameterBlockConstant(block)) n += problem.ParameterBlockSize(block);
  }
  return n;
}

// The linear solver of a generative solve: each such problem has one dense weight block, so
// the normal equations are a dense P x P matrix. Up to a few hundred weights, forming and
// factoring it (Eigen GEMM) is cheapest; beyond, forming it over thousands of residuals costs
// O(rows P^2) per step (seconds at P = 762, K = 10), while conjugate gradients on J itself cost
// O(rows P) per inner iteration. No preconditioner: Ceres' Jacobi preconditioner for a single
// block is that block's full P x P matrix, the very cost avoided. An inexact step is enough:
// the trust region judges it like any other.
constexpr int kDenseGenerativeLimit = 128;
void configure_generative_solver(int parameters, ceres::Solver::Options* options) {
  if (parameters <= kDenseGenerativeLimit) {
    options->linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    return;
  }
  options->linear_solver_type = ceres::CGNR;
  options->preconditioner_type = ceres::IDENTITY;
  options->max_linear_solver_iterations = 20;
}

// The sparse Cholesky of the banded variational solves: CXSparse's simplicial factorisation
// where this Ceres has it (Ceres 2.1; 2.2 dropped it). CHOLMOD's supernodal factorisation, the
// default, opens an OpenMP region of a fixed 4 threads for each supernode whatever
// OMP_NUM_THREADS says, and on these narrow bands that is mostly thread wake-ups and page
// faults. Not Eigen's simplicial factorisation, as fast as CXSparse's: Ceres' Eigen path frees
// memory that its inlined Eigen templates allocated differently in this binary (an
// AddressSanitizer bad-free).
ceres::SparseLinearAlgebraLibraryType banded_sparse_library() {
#if CERES_VERSION_MAJOR == 2 && CERES_VERSION_MINOR < 2
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::CX_SPARSE)) return ceres::CX_SPARSE;
#endif
  return ceres::SUITE_SPARSE;
}

void add_summary(const ceres::Solver::Summary& summary, SolveTimes* times) {
  ++times->solves;
  times->iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
  times->total += summary.total_time_in_seconds;
  times->linear_solver += summary.linear_solver_time_in_seconds;
  times->jacobian_evaluation += summary.jacobian_evaluation_time_in_seconds;
  times->residual_evaluation += summary.residual_evaluation_time_in_seconds;
}

// Sparse normal Cholesky by default: the variational problems are banded (frames couple only
// through the lags). `generative`: the linear solver of configure_generative_solver. The
// solve's times are added to *times.
void solve_part(ceres::Problem* problem, int iterations, int num_threads, TrustRegionMemory* memory,
                SolveTimes* times, bool generative = false) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.sparse_linear_algebra_library_type = banded_sparse_library();
  if (generative) configure_generative_solver(free_parameters(*problem), &options);
  // Up to `iterations` accepted steps, and at most `iterations` + kExtraTries rejected ones.
  // With as many rejections as steps only, a fresh noise draw far from the last one can end a
  // round without a step, and the generative solve then fits the draw that the variational
  // solve has not absorbed (the ELBO falls sharply in that round); ten extra tries let the
  // variational solve find its step.
  constexpr int kExtraTries = 10;
  StopAfterAcceptedSteps stop(iterations);
  options.max_num_iterations = 2 * iterations + kExtraTries;
  options.num_threads = num_threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.initial_trust_region_radius = std::clamp(memory->radius(), 1e-8, 1e8);
  options.callbacks.push_back(memory);
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  add_summary(summary, times);
}

void solve_part(ceres::Problem* problem, const RoundSettings& settings, TrustRegionMemory* memory, SolveTimes* times) {
  solve_part(problem, settings.iterations, settings.num_threads, memory, times);
}

// The problem options a round's settings ask for (every field named: the struct grows).
ElboProblemOptions elbo_problem_options(const RoundSettings& settings) {
  ElboProblemOptions options;
  options.kl_weight = settings.kl_weight;
  options.sampled_reconstruction = settings.sampled_reconstruction;
  options.learn_initial_priors = settings.learn_initial_priors;
  options.transition_frames = settings.transition_frames;
  options.min_state_weight = settings.min_state_weight;
  if (settings.train) {
    options.transition_prior_centre = settings.transition_prior_centre;
    options.transition_prior_sd = settings.transition_prior_sd;
  }
  return options;
}

// The alternating rounds as independent problems (see VariationalProblem and
// GenerativeProblems): per-sequence variational solves, in parallel; then the closed-form
// emission and per-state transition and switching solves, in parallel.
class SplitSolver {
 public:
  SplitSolver(GenerativeParams* params, const std::vector<SequenceTerms>& terms, const RoundSettings& settings)
      : params_(params), terms_(terms), settings_(settings) {
    const ElboProblemOptions options = elbo_problem_options(settings);
    std::vector<long> frames;
    for (const SequenceTerms& t : terms) {
      variational_.push_back(std::make_unique<VariationalProblem>(params, t, options));
      frames.push_back(variational_.back()->num_frames());
    }
    variational_order_ = biggest_first(frames);
    variational_memory_.resize(variational_.size());
    variational_times_.resize(variational_.size());
    if (settings.train) {
      generative_ = std::make_unique<GenerativeProblems>(params, terms, options);
      generative_memory_.resize(generative_->size());
      generative_times_.resize(generative_->size());
    }
  }

  void solve_variational() {
    parallel_for(static_cast<int>(variational_.size()), settings_.num_threads, [&](int i) {
      const int n = variational_order_[i];
      variational_[n]->refresh_emission();
      variational_[n]->prepare_round();
      solve_part(&variational_[n]->problem(), settings_.iterations, 1, &variational_memory_[n], &variational_times_[n]);
    });
  }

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
    parallel_for(generative_->size(), settings_.num_threads, [&](int i) {
      const int n = order[i];
      if (generative_->num_residual_blocks(n) == 0) return;  // a sampled state that holds no frame yet
      solve_part(&generative_->problem(n), settings_.generative_iterations, 1, &generative_memory_[n],
                 &generative_times_[n], true);
    });
  }

 private:
  GenerativeParams* params_;
  std::vector<SequenceTerms> terms_;
  RoundSettings settings_;
  std::vector<std::unique_ptr<VariationalProblem>> variational_;
  std::unique_ptr<GenerativeProblems> generative_;
  std::vector<int> variational_order_;
  std::vector<TrustRegionMemory> variational_memory_, generative_memory_;
  std::vector<SolveTimes> variational_times_, generative_times_;
};

// Stops when the mean ELBO per entry of the last `window` rounds is no better than that of
// the window before by more than the tolerance or than one standard error of the difference:
// the per-round ELBO is a noisy (reparameterised) estimate, and once the steps are smaller than
// that noise, more rounds only redraw it.
bool converged(const std::vector<RoundRecord>& history, const RoundSettings& settings) {
  const int n = static_cast<int>(history.size());
  const int w = settings.window;
  if (n < settings.min_rounds || n < 2 * w) return false;
  auto window_stats = [&](int end, double* mean, double* variance) {
    double sum = 0.0, sum_sq = 0.0;
    for (int i = end - w; i < end; ++i) {
      const double v = history[i].terms.elbo_per_entry();
      sum += v;
      sum_sq += v * v;
    }
    *mean = sum / w;
    *variance = w > 1 ? std::max(sum_sq / w - *mean * *mean, 0.0) * w / (w - 1) : 0.0;
  };
  double recent, recent_var, previous, previous_var;
  window_stats(n, &recent, &recent_var);
  window_stats(n - w, &previous, &previous_var);
  const double standard_error = std::sqrt((recent_var + previous_var) / w);
  return recent - previous < std::max(settings.tolerance * std::max(1.0, std::abs(recent)), standard_error);
}

// A round whose ELBO fell by more than kMaxElboDropPerEntry nats per observed entry below the
// round before: a step that blew a transition up while staying finite (in training; the
// convergence rule then sees only a wide window), or in inference a posterior step that did
// the same (inference then "converges" at the collapsed ELBO, with a worse prediction). Rolled
// back like a non-finite round. The per-round estimate's own noise is a small fraction of a
// nat per entry where the model fits, but grows with the ELBO's magnitude where it does not
// (inference on held-out data unlike the training data can start hundreds of nats per entry
// below zero and move by a large share of that from round to round). Hence a collapse is a drop of 5 nats per entry and
// of twice the last round's magnitude.
constexpr double kMaxElboDropPerEntry = 5.0;
constexpr double kRollbackRadiusScale = 0.1;  // per consecutive rollback
bool collapsed(const std::vector<RoundRecord>& history, double elbo_before, const ElboTerms& now) {
  const double before = history.empty() ? elbo_before : history.back().terms.elbo_per_entry();
  return std::isfinite(before) && now.elbo_per_entry() < before - std::max(kMaxElboDropPerEntry, 2.0 * std::abs(before));
}

FitReport run_rounds(const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors) {
  const auto start = Clock::now();
  const int k = params->config.latent_dim;
  std::vector<RowMatrix> noise;
  std::vector<SequenceTerms> terms;
  for (size_t n = 0; n < data.size(); ++n) noise.push_back(RowMatrix::Zero(data[n]->rows(), k));
  for (size_t n = 0; n < data.size(); ++n) {
    // The switching terms take pointers into q(s_t | s_{t-1}): allocated before they are built.
    if (settings.state_posterior == StatePosterior::kChain) prepare_state_transition(&(*posteriors)[n]);
    terms.push_back({data[n], &(*posteriors)[n], &noise[n], ranges[n].first_free, ranges[n].end});
  }
  // The joint strategy keeps one problem over everything; otherwise the split problems.
  const bool joint = settings.train && settings.strategy == SolveStrategy::kJoint;
  std::unique_ptr<ElboProblem> elbo;
  std::unique_ptr<SplitSolver> split;
  if (joint) {
    elbo = std::make_unique<ElboProblem>(params, terms, elbo_problem_options(settings));
  } else {
    split = std::make_unique<SplitSolver>(params, terms, settings);
  }
  std::vector<long> frames;
  for (const RowMatrix* x : data) frames.push_back(x->rows());
  const std::vector<int> order = biggest_first(frames);
  const int num_sequences = static_cast<int>(data.size());

  std::normal_distribution<double> normal(0.0, 1.0);
  SolverTimes joint_times;  // of the joint problem's solves (the split solver keeps its own)
  auto solver_times = [&]() { return split ? split->times() : joint_times; };
  auto update_states = [&](bool at_means, bool update_q = true) {
    // The noise is drawn in sequence order, so a fit does not depend on the thread count.
    for (size_t n = 0; n < data.size(); ++n) {
      const auto& range = ranges[n];
      for (int t = range.first_free; t < range.end; ++t) {
        for (int i = 0; i < k; ++i) noise[n](t, i) = at_means ? 0.0 : normal(*rng);
      }
    }
    if (!update_q) return;
    parallel_for(num_sequences, settings.num_threads, [&](int i) {
      const int n = order[i];
      const RowMatrix z = sample_latents((*posteriors)[n], noise[n]);
      update_state_posteriors(settings.state_posterior, *params, z, &(*posteriors)[n], ranges[n].first_free,
                              ranges[n].end);
    });
  };
  auto evaluate = [&]() {
    std::vector<ElboTerms> parts(data.size());
    parallel_for(num_sequences, settings.num_threads, [&](int i) {
      const int n = order[i];
      const RowMatrix z = sample_latents((*posteriors)[n], noise[n]);
      parts[n] = evaluate_elbo(*params, *data[n], (*posteriors)[n], z, ranges[n].first_free, ranges[n].end);
    });
    ElboTerms total;
    for (const ElboTerms& part : parts) total += part;
    return total;
  };
  auto solve_variational = [&](SolveMemory* memory) {
    if (split) {
      split->solve_variational();
      return;
    }
    elbo->hold_generative(true);
    solve_part(&elbo->problem(), settings, &memory->variational, &joint_times.variational);
    elbo->hold_generative(false);
  };
  auto solve = [&](SolveMemory* memory) {
    if (split) {
      split->solve_variational();
      if (settings.train) split->solve_generative(rng);
      return;
    }
    solve_part(&elbo->problem(), settings, &memory->variational, &joint_times.joint);
  };

  FitReport report;
  SolveMemory memory;
  // Every trust-region radius of this run (the shared two, then the split problems'), what a
  // rollback restores with the parameters.
  auto radii = [&]() {
    std::vector<double> out = {memory.variational.radius(), memory.generative.radius()};
    if (split) for (double r : split->radii()) out.push_back(r);
    return out;
  };
  auto set_radii = [&](std::vector<double> r, double scale) {
    for (double& x : r) x *= scale;
    memory.variational.set_radius(r[0]);
    memory.generative.set_radius(r[1]);
    if (split) split->set_radii(r, 2);
  };
  GenerativeParams last_good_params = *params;
  std::vector<VariationalParams> last_good_posteriors = *posteriors;
  std::vector<double> last_good_radii = radii();
  constexpr int kMaxConsecutiveFailures = 5;
  int failures = 0, non_finite_failures = 0;
  int first_round = 1;
  double seconds_before = 0.0;  // of the rounds before a resumed checkpoint
  if (settings.resume) {
    // Continue a checkpoint: its rounds, counters, random streams and trust regions (the
    // parameters and posteriors are already in place).
    const FitCheckpoint& cp = *settings.resume;
    report.history = cp.history;
    report.rounds = cp.history.empty() ? 0 : cp.history.back().round;
    seconds_before = cp.history.empty() ? 0.0 : cp.history.back().seconds;
    first_round = cp.next_round;
    failures = cp.failures;
    std::istringstream state(cp.rng_state);
    state >> *rng >> normal;
    if (!state) throw InputError("--resume: the checkpoint's random-number state cannot be read");
    const bool radii_ok = cp.trust_radii.size() >= 2 && (!split || split->set_radii(cp.trust_radii, 2)) &&
                          (split || cp.trust_radii.size() == 2);
    if (!radii_ok) throw InputError("--resume: the checkpoint's trust regions do not fit this problem (other data or options?)");
    memory.variational.set_radius(cp.trust_radii[0]);
    memory.generative.set_radius(cp.trust_radii[1]);
    last_good_radii = cp.last_good_radii.size() == cp.trust_radii.size() ? cp.last_good_radii : radii();
  }
  // After round `round`: a checkpoint when one is due or the run was interrupted.
  auto checkpoint = [&](int round) {
    const bool interrupted = settings.interrupt && *settings.interrupt;
    const bool due = settings.checkpoint_every > 0 && (round + settings.round_offset) % settings.checkpoint_every == 0;
    if (!settings.save_checkpoint || (!interrupted && !due)) return;
    FitCheckpoint cp;
    cp.model.params = *params;
    cp.posteriors = *posteriors;
    cp.history = report.history;
    cp.next_round = round + 1;
    cp.failures = failures;
    std::ostringstream state;
    state << *rng << ' ' << normal;
    cp.rng_state = state.str();
    cp.trust_radii = radii();
    cp.last_good_radii = last_good_radii;
    cp.transition_prior_centre = settings.transition_prior_centre;
    settings.save_checkpoint(cp);
    if (interrupted) throw FitInterrupted("interrupted after round " + std::to_string(round), round);
  };
  for (int round = first_round; round <= settings.max_rounds; ++round) {
    // Warm-up: while the per-state networks specialise on the initial assignment, q(s) stays;
    // updated from the first round, a flexible network per state can learn to follow every
    // regime, and the states then drift into an arbitrary split.
    update_states(false, !(settings.train && round <= settings.state_warmup_rounds));
    solve(&memory);
    if (settings.train) update_observation_noise(data, *posteriors, settings.min_obs_sd, params);
    const ElboTerms terms_now = evaluate();
    const bool finite = std::isfinite(terms_now.elbo());
    if (!finite || collapsed(report.history, settings.elbo_before, terms_now)) {
      // Numerical safety: roll back to the last good round and try again with fresh noise and
      // smaller trust regions (the same radii can take the same overlong step again, round
      // after round).
      *params = last_good_params;
      *posteriors = last_good_posteriors;
      ++failures;
      if (!finite) ++non_finite_failures;
      set_radii(last_good_radii, std::pow(kRollbackRadiusScale, failures));
      // Inference whose retries all fell far but stayed finite keeps the last good round's
      // posterior, which is as good as the rounds got (a short filtered window with sampled
      // reconstruction did so at its first frames).
      if (failures >= kMaxConsecutiveFailures && !settings.train && non_finite_failures == 0 && !report.history.empty()) {
        report.stop_reason = "stopped at round " + std::to_string(report.rounds) + ": the next " + std::to_string(failures) +
                             " tries collapsed";
        break;
      }
      if (failures >= kMaxConsecutiveFailures) {
        // Stop with the last good round's model rather than lose the work done.
        report.numerical_failure = true;
        report.stop_reason = "the ELBO became non-finite or collapsed in " + std::to_string(failures) +
                             " consecutive rounds (up to round " + std::to_string(round + settings.round_offset) + ")";
        if (!settings.train) break;  // inference reports it as an error (infer_posteriors)
        report.stop_reason += "; the model is that of round " + std::to_string(report.rounds + settings.round_offset) +
                              ", the last good one; try a larger --min-obs-sd or a smaller --latent";
        break;
      }
      checkpoint(round);
      continue;
    }
    failures = non_finite_failures = 0;
    last_good_params = *params;
    last_good_posteriors = *posteriors;
    last_good_radii = radii();
    const double seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
    report.history.push_back({round, terms_now, params->obs_sd, seconds});
    report.rounds = round;
    if (settings.on_round) settings.on_round(round + settings.round_offset, terms_now, seconds + settings.seconds_offset);
    if (settings.on_model) settings.on_model(round, *params);
    if (converged(report.history, settings)) {
      report.converged = true;
      break;
    }
    checkpoint(round);
  }
  if (report.numerical_failure) {
    report.final_terms = report.history.empty() ? ElboTerms{} : report.history.back().terms;
    report.seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
    report.solver_times = solver_times();
    return report;  // the polish below would start from the same unstable point
  }
  // Polish at the posterior means: one more variational solve with the noise at zero, so the
  // reported latents do not carry the jitter of the last draw; then q(s) and the ELBO there.
  update_states(true);
  solve_variational(&memory);
  update_states(true);
  report.final_terms = evaluate();
  report.seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
  report.solver_times = solver_times();
  return report;
}

std::vector<const RowMatrix*> pointers(const std::vector<RowMatrix>& data) {
  std::vector<const RowMatrix*> out;
  for (const auto& x : data) out.push_back(&x);
  return out;
}

// Rounds of inference: the generative blocks held, one joint variational problem per sequence.
RoundSettings inference_settings(const InferOptions& options,
                                 std::function<void(int, const ElboTerms&, double)> on_round) {
  RoundSettings settings{options.max_rounds, options.min_rounds, options.iterations_per_round,
                         options.convergence_window, options.elbo_tolerance, options.kl_weight,
                         options.sampled_reconstruction, false, false, SolveStrategy::kJoint, options.num_threads,
                         0.0, std::move(on_round)};
  settings.min_state_weight = options.min_state_weight;
  settings.state_posterior = options.state_posterior;
  return settings;
}

}  // namespace

void validate_training_data(const std::vector<Sequence>& sequences, const ModelConfig& config) {
  config.validate();
  if (sequences.empty()) throw InputError("--data: no sequences given");
  const Sequence& first = sequences.front();
  long frames = 0;
  for (const Sequence& s : sequences) {
    const std::string where = s.source.empty() ? s.name : s.source;
    if (s.columns != first.columns) {
      throw InputError(where + ": columns differ from those of " + (first.source.empty() ? first.name : first.source) +
                       " (" + std::to_string(s.columns.size()) + " vs " + std::to_string(first.columns.size()) +
                       " columns); every sequence of a fit must have the same channels in the same order");
    }
    if (s.num_frames() < config.max_lag() + 1) {
      throw InputError(where + ": " + std::to_string(s.num_frames()) + " frames, but lags up to " +
                       std::to_string(config.max_lag()) + " need at least " + std::to_string(config.max_lag() + 1));
    }
    if (s.values.array().isNaN().all()) throw InputError(where + ": every value is missing");
    check_value_range(s);
    check_channel_spread(s);
    frames += s.num_frames();
  }
  for (int c = 0; c < first.num_channels(); ++c) {
    bool any = false;
    for (const Sequence& s : sequences) any = any || !s.values.col(c).array().isNaN().all();
    if (!any) throw InputError("channel '" + first.columns[c] + "' is missing in every frame of every sequence; drop it");
  }
  if (frames < config.num_states) {
    throw InputError("--states " + std::to_string(config.num_states) + " is more than the " + std::to_string(frames) +
                     " frames of data");
  }
}

namespace {

// A checkpoint continues only the fit it came from: same options, channels and data.
void check_checkpoint_matches(const FitCheckpoint& cp, const Model& model, const ModelConfig& config,
                              const std::vector<RowMatrix>& data) {
  const std::string what = "--resume: the checkpoint is of another fit: ";
  const ModelConfig& c = cp.model.params.config;
  if (c.num_states != config.num_states || c.latent_dim != config.latent_dim || c.lags != config.lags ||
      c.transition != config.transition || c.switching != config.switching) {
    throw InputError(what + "it has S=" + std::to_string(c.num_states) + " K=" + std::to_string(c.latent_dim) + " lags {" +
                     format_lags(c.lags) + "} " + to_string(c.transition) + ", this fit S=" + std::to_string(config.num_states) +
                     " K=" + std::to_string(config.latent_dim) + " lags {" + format_lags(config.lags) + "} " +
                     to_string(config.transition));
  }
  if (cp.model.fit_options != model.fit_options) {
    throw InputError(what + "its options are '" + cp.model.fit_options + "', this fit's are '" + model.fit_options + "'");
  }
  if (cp.model.columns != model.columns) throw InputError(what + "its channels differ from the data's");
  if (cp.model.training_frames != model.training_frames || cp.posteriors.size() != data.size()) {
    throw InputError(what + "it was fitted on " + std::to_string(cp.posteriors.size()) + " sequences of " +
                     std::to_string(cp.model.training_frames) + " frames, the data has " + std::to_string(data.size()) +
                     " of " + std::to_string(model.training_frames));
  }
  for (size_t n = 0; n < data.size(); ++n) {
    if (cp.posteriors[n].num_frames() != data[n].rows()) throw InputError(what + "sequence " + std::to_string(n + 1) + " has other frames");
  }
  if ((cp.model.normalization.offset.array() != model.normalization.offset.array()).any() ||
      (cp.model.normalization.scale.array() != model.normalization.scale.array()).any()) {
    throw InputError(what + "the data's normalisation differs (other values in the files?)");
  }
}

// Rounds of the pre-fit that apply to this model (0 where the pre-fit model is the model).
int prefit_length(const FitOptions& options, const ModelConfig& config) {
  switch (options.prefit) {
    case Prefit::kNone: return 0;
    case Prefit::kOneState: return config.num_states > 1 ? options.prefit_rounds_used() : 0;
    case Prefit::kLinear: return config.transition != TransitionType::kLinear ? options.prefit_rounds_used() : 0;
  }
  return 0;
}

// Fits the pre-fit model for settings.max_rounds rounds from *params' initialisation and
// leaves *params and *posteriors where the fit proper starts.
FitReport run_prefit(Prefit prefit, const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors) {
  if (prefit == Prefit::kLinear) {
    GenerativeParams linear = linear_part_of(*params);
    const FitReport report = run_rounds(data, ranges, settings, rng, &linear, posteriors);
    plant_linear_transitions(linear, params);
    return report;
  }
  std::vector<RowMatrix> assignment;
  for (VariationalParams& q : *posteriors) assignment.push_back(q.state_prob);
  GenerativeParams single = one_state_part_of(*params, posteriors);
  const FitReport report = run_rounds(data, ranges, settings, rng, &single, posteriors);
  spread_one_state(single, params);
  for (size_t n = 0; n < posteriors->size(); ++n) {
    (*posteriors)[n].state_prob = assignment[n];
    (*posteriors)[n].state_transition.resize(0, 0);
  }
  return report;
}

// The pre-fit's rounds followed by the fit proper's (numbered from 1), numbered through.
std::vector<RoundRecord> after_prefit(const FitReport& prefit, int prefit_rounds, std::vector<RoundRecord> main) {
  for (RoundRecord& r : main) {
    r.round += prefit_rounds;
    r.seconds += prefit.seconds;
  }
  main.insert(main.begin(), prefit.history.begin(), prefit.history.end());
  return main;
}

FitReport after_prefit(const FitReport& prefit, int prefit_rounds, FitReport main) {
  main.history = after_prefit(prefit, prefit_rounds, std::move(main.history));
  main.rounds += prefit_rounds;
  main.seconds += prefit.seconds;
  main.solver_times += prefit.solver_times;
  return main;
}

// A checkpoint of a fit with a pre-fit (always taken after it) as the fit proper's own, and
// the pre-fit's rounds. Seconds count from the pre-fit's last recorded round (not its polish).
FitCheckpoint main_phase_of(const FitCheckpoint& cp, int prefit_rounds, FitReport* prefit) {
  if (cp.next_round <= prefit_rounds) {
    throw InputError("--resume: the checkpoint was taken during the pre-fit (round " +
                     std::to_string(cp.next_round - 1) + " of " + std::to_string(prefit_rounds) + ")");
  }
  FitCheckpoint main = cp;
  main.history.clear();
  *prefit = FitReport{};
  for (const RoundRecord& r : cp.history) {
    if (r.round <= prefit_rounds) prefit->history.push_back(r);
  }
  prefit->rounds = prefit_rounds;
  prefit->seconds = prefit->history.empty() ? 0.0 : prefit->history.back().seconds;
  for (RoundRecord r : cp.history) {
    if (r.round <= prefit_rounds) continue;
    r.round -= prefit_rounds;
    r.seconds -= prefit->seconds;
    main.history.push_back(r);
  }
  main.next_round -= prefit_rounds;
  return main;
}

}  // namespace

FitResult fit_model(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options) {
  validate_training_data(sequences, config);
  if (options.segment_duration > 0 && uses_state_layer(config, options) && !(sequences.front().frame_rate > 0)) {
    const std::string where = sequences.front().source.empty() ? sequences.front().name : sequences.front().source;
    throw InputError(where + ": --segment-duration is in seconds, but the data has no frame rate (give it with --fps)");
  }
  if (options.stop == StopRule::kValidation) return fit_with_validated_rounds(sequences, config, options);
  FitResult result;
  Model& model = result.model;
  model.columns = sequences.front().columns;
  model.seed = options.seed;
  model.fit_options = options.describe();
  model.library_version = library_version();
  model.frame_rate = sequences.front().frame_rate;

  std::vector<const RowMatrix*> raw;
  for (const Sequence& s : sequences) raw.push_back(&s.values);
  model.normalization = Normalization::compute(raw, options.normalization);
  std::vector<RowMatrix> data;
  std::vector<RangeOfFrames> ranges;
  for (const Sequence& s : sequences) {
    data.push_back(model.normalization.apply(s.values));
    ranges.push_back({0, s.num_frames()});
    model.training_frames += s.num_frames();
  }

  std::mt19937_64 rng(options.seed);
  if (options.resume_from) {
    check_checkpoint_matches(*options.resume_from, model, config, data);
    model.params = options.resume_from->model.params;
    result.posteriors = options.resume_from->posteriors;  // the random state is restored by run_rounds
  } else {
    model.params = GenerativeParams::zeros(config, sequences.front().num_channels());
    InitializationOptions init;
    init.min_obs_sd = options.min_obs_sd;
    init.state_confidence = options.initial_state_confidence;
    init.method = options.initialization;
    initialize_model(pointers(data), init, &rng, &model.params, &result.posteriors);
  }
  if (uses_state_layer(config, options)) {
    const ArHmmFit layer = fit_state_layer(data, model.frame_rate, config, options);
    model.state_layer = layer.model;
    for (size_t n = 0; n < data.size(); ++n) result.posteriors[n].state_evidence = ar_hmm_log_evidence(layer.model, data[n]);
    if (!options.resume_from) initialize_from_states(layer.state_prob, options.initial_state_confidence, &model.params, &result.posteriors);
  }

  RoundSettings settings{options.max_rounds, options.min_rounds, options.iterations_per_round,
                               options.convergence_window, options.elbo_tolerance, options.kl_weight,
                               options.sampled_reconstruction, options.learn_initial_priors, true, options.strategy, options.num_threads,
                               options.min_obs_sd, options.on_round};
  settings.generative_iterations = options.generative_iterations;
  settings.on_model = options.on_model;
  settings.state_warmup_rounds = options.state_warmup_rounds;
  settings.transition_frames = options.transition_frames;
  settings.min_state_weight = options.min_state_weight;
  settings.state_posterior = options.state_posterior;
  settings.checkpoint_every = options.checkpoint_every;
  settings.interrupt = options.interrupt;
  const int prefit_rounds = prefit_length(options, config);
  FitReport prefit_report;  // of the pre-fit, when there is one
  FitCheckpoint main_phase;
  settings.resume = options.resume_from;
  if (options.resume_from && prefit_rounds > 0) {
    main_phase = main_phase_of(*options.resume_from, prefit_rounds, &prefit_report);
    settings.resume = &main_phase;
  }
  if (!options.checkpoint_path.empty()) {
    settings.save_checkpoint = [&](const FitCheckpoint& state) {
      FitCheckpoint cp = state;
      if (prefit_rounds > 0) {
        cp.history = after_prefit(prefit_report, prefit_rounds, state.history);
        cp.next_round += prefit_rounds;
      }
      const GenerativeParams params = cp.model.params;
      cp.model = model;  // provenance, normalisation and columns of this fit
      cp.model.params = params;
      save_checkpoint(cp, options.checkpoint_path);
    };
  }
  if (prefit_rounds > 0 && !options.resume_from) {
    RoundSettings first = settings;
    first.max_rounds = first.min_rounds = prefit_rounds;
    first.save_checkpoint = nullptr;
    first.on_model = nullptr;
    prefit_report = run_prefit(options.prefit, pointers(data), ranges, first, &rng, &model.params, &result.posteriors);
  }
  settings.round_offset = prefit_rounds;
  settings.seconds_offset = prefit_report.seconds;
  if (!prefit_report.history.empty()) settings.elbo_before = prefit_report.history.back().terms.elbo_per_entry();
  // After the one-state pre-fit every state's transition is the same, so q(s) computed from
  // them would forget the initial assignment: the first round of the fit proper keeps it, and
  // each state's network first moves towards its own frames.
  if (prefit_rounds > 0 && options.prefit == Prefit::kOneState) {
    settings.state_warmup_rounds = std::max(settings.state_warmup_rounds, 1);
    // The prior's centre: the pre-fit's transition, now every state's (a resumed fit's from its
    // checkpoint; one of format 1 has none, its fit had no prior, and goes on without it).
    if (options.state_prior_sd > 0.0) {
      settings.transition_prior_centre =
          options.resume_from ? options.resume_from->transition_prior_centre : model.params.transition.front();
      if (!settings.transition_prior_centre.empty()) settings.transition_prior_sd = options.state_prior_sd;
    }
  }
  result.report = run_rounds(pointers(data), ranges, settings, &rng, &model.params, &result.posteriors);
  if (prefit_rounds > 0) result.report = after_prefit(prefit_report, prefit_rounds, std::move(result.report));
  model.carry_sd = carried_residual_sd(model.params, pointers(data), result.posteriors);
  model.error_autocorrelation = carried_error_autocorrelation(model.params, pointers(data), result.posteriors);
  return result;
}

std::vector<RowMatrix> normalise_for_model(const Model& model, const std::vector<Sequence>& sequences) {
  std::vector<RowMatrix> out;
  for (const Sequence& s : sequences) {
    const std::string where = s.source.empty() ? s.name : s.source;
    if (s.columns != model.columns) {
      std::string detail = std::to_string(s.num_channels()) + " columns, the model has " + std::to_string(model.columns.size());
      for (size_t c = 0; c < std::min(s.columns.size(), model.columns.size()); ++c) {
        if (s.columns[c] != model.columns[c]) {
          detail = "column " + std::to_string(c + 1) + " is '" + s.columns[c] + "', the model expects '" + model.columns[c] + "'";
          break;
        }
      }
      throw InputError(where + ": channels do not match the model (" + detail + ")");
    }
    if (s.num_frames() < model.config().max_lag() + 1) {
      throw InputError(where + ": " + std::to_string(s.num_frames()) + " frames, but the model's lags need at least " +
                       std::to_string(model.config().max_lag() + 1));
    }
    check_value_range(s);
    out.push_back(model.normalization.apply(s.values));
    check_normalised_range(s, out.back());
  }
  return out;
}

bool uses_state_layer(const ModelConfig& config, const FitOptions& options) {
  return options.states_from == StateSource::kData && config.num_states > 1;
}

ArHmmFit fit_state_layer(const std::vector<RowMatrix>& normalised, double frame_rate, const ModelConfig& config,
                         const FitOptions& options) {
  // Its own generator, seeded from the fit's seed: the layer is refitted identically on
  // --resume and by the validation checks, and the fit's own stream is left as it was.
  ArHmmOptions layer_options;
  layer_options.states = config.num_states;
  layer_options.seed = options.seed;
  layer_options.segment_frames = options.segment_duration * frame_rate;
  return fit_ar_hmm(pointers(normalised), layer_options);
}

VariationalParams initial_model_posterior(const Model& model, const RowMatrix& normalised, bool causal) {
  VariationalParams q = initial_posterior(model.params, normalised, causal);
  if (!model.state_layer.empty()) q.state_evidence = ar_hmm_log_evidence(model.state_layer, normalised);
  return q;
}

std::vector<VariationalParams> infer_posteriors(const Model& model, const std::vector<RowMatrix>& normalised,
                                                const InferOptions& options, FitReport* report) {
  GenerativeParams params = model.params;  // held constant; a copy keeps the model untouched
  std::vector<VariationalParams> posteriors;
  std::vector<RangeOfFrames> ranges;
  for (const RowMatrix& x : normalised) {
    posteriors.push_back(initial_model_posterior(model, x));
    const RowMatrix z = posteriors.back().mean;
    update_state_posteriors(options.state_posterior, params, z, &posteriors.back());
    ranges.push_back({0, static_cast<int>(x.rows())});
  }
  std::mt19937_64 rng(options.seed);
  FitReport r = run_rounds(pointers(normalised), ranges, inference_settings(options, options.on_round), &rng, &params,
                           &posteriors);
  if (r.numerical_failure) throw std::runtime_error("inference: " + r.stop_reason + "; is the data far outside the training range?");
  if (report) *report = r;
  return posteriors;
}

void refine_posterior_range(const Model& model, const RowMatrix& normalised, int first_free, int end,
                            const InferOptions& options, VariationalParams* posterior) {
  GenerativeParams params = model.params;
  std::vector<VariationalParams> posteriors{*posterior};
  std::mt19937_64 rng(options.seed + static_cast<uint64_t>(end));
  const FitReport r = run_rounds({&normalised}, {{first_free, end}}, inference_settings(options, nullptr), &rng, &params,
                                 &posteriors);
  if (r.numerical_failure) throw std::runtime_error("filtered inference at frame " + std::to_string(end) + ": " + r.stop_reason);
  *posterior = std::move(posteriors.front());
}

}  // namespace switchdyn
