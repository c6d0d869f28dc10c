#pragma once
// Fitting and inference by alternating stochastic rounds: each round draws reparameterisation
// noise, updates q(s) in closed form (eq. 7), and takes a few Ceres iterations on the negative
// ELBO; a convergence rule on the ELBO (or a maximum number of rounds) ends it.

#include <csignal>
#include <cstdint>
#include <stdexcept>
#include <functional>
#include <string>
#include <vector>

#include "ceres_model/model_config.h"
#include "ceres_model/parameters.h"
#include "datasets/sequence.h"
#include "solvers/model/model.h"
#include "solvers/model/normalization.h"
#include "solvers/train/initialization_method.h"
#include "solvers/variational/elbo_terms.h"
#include "solvers/variational/state_posterior_family.h"

namespace switchdyn {

class ProcessGroup;  // solvers/runtime/distributed.h

enum class SolveStrategy {
  kAlternating,  // variational blocks with the generative ones held, then the reverse
  kJoint,        // all blocks in one solve
};

std::string to_string(SolveStrategy strategy);
SolveStrategy parse_solve_strategy(const std::string& text);

struct FitCheckpoint;
struct ArHmmFit;  // solvers/train/ar_hmm.h

// The model fitted first (fit --prefit): its rounds are numbered 1..prefit_rounds in reports
// and checkpoints, the fit proper's after them.
enum class Prefit {
  kNone,
  // S = 1: one transition fitted to every frame, then copied into every state, q(s) back at the
  // initial assignment: each state starts from the one-state fit and specialises from there,
  // instead of from a regression on its initial frames alone. Only where S >= 2.
  kOneState,
  // Each transition reduced to its linear part (rSLDS-like), then planted into the network so
  // that it computes exactly the same transition: the states keep what the linear dynamics tell
  // apart (the pendulum's swing direction). Only for nonlinear transitions.
  kLinear,
};
std::string to_string(Prefit prefit);
Prefit parse_prefit(const std::string& text);  // "none" | "one-state" | "linear"
// Rounds of each pre-fit unless FitOptions::prefit_rounds says: one-state 15, linear 8. The
// linear pre-fit is short so that the networks are not committed to their linear start; the
// one-state pre-fit is longer because the states' accuracy on real data needs that start.
// (The measurements behind this header's defaults: docs/design_measurements.md, "solvers/train/fit.h".)
int default_prefit_rounds(Prefit prefit);

// How the fit proper decides how many rounds to run (fit --stop).
enum class StopRule {
  kElbo,  // the convergence rule on the windowed ELBO (convergence_window, elbo_tolerance)
  // The number of rounds whose model predicts held-out ends of the training sequences best
  // (solvers/train/validated_rounds.h), then a fit on all of the data for that many rounds. The ELBO
  // cannot see when the dynamics stop improving or start to overfit: it can stay flat while the
  // held-out error still falls, and keep rising while the held-out error rises.
  kValidation,
};
std::string to_string(StopRule rule);
StopRule parse_stop_rule(const std::string& text);  // "elbo" | "validation"

// Where the motion states' frame evidence comes from (fit --states-from).
enum class StateSource {
  // The state layer (solvers/train/ar_hmm.h): an AR-HMM on the data's principal coordinates, fitted
  // first; q(s) weighs its evidence, the deep prior is fitted to its states.
  kData,
  // The paper's: q(s) weighs each state's deep transition density (eq. 7).
  kDynamics,
};
std::string to_string(StateSource source);
StateSource parse_state_source(const std::string& text);  // "data" | "dynamics"

struct FitOptions {
  int max_rounds = 150;
  int min_rounds = 10;
  // Accepted Ceres steps per variational sub-solve and round (with at most as many rejected
  // ones again: a rejected step does not use up the round). Two reach about the ELBO per
  // round of three, for two thirds of the work.
  int iterations_per_round = 2;
  // Accepted Ceres steps per round of each generative solve (one per state's transition weights,
  // on sampled frames, one per state's switching logits; the emission is closed form); one
  // step per round, with the trust region carried across rounds.
  int generative_iterations = 1;
  int state_warmup_rounds = 0;       // first rounds that keep the initial q(s) (see fit.cc)
  // A simpler model fitted in the first prefit_rounds rounds, which the fit proper starts from
  // (see Prefit); the fit proper's convergence rule, min_rounds and max_rounds count its own
  // rounds only. The one-state pre-fit by default: every state starts from dynamics that all
  // frames trained.
  Prefit prefit = Prefit::kOneState;
  // < 0: the pre-fit's own default (default_prefit_rounds).
  int prefit_rounds = -1;
  // Frames drawn (by q_t(s)) for each state's transition-weight solve per round; 0 = all. An
  // unbiased estimate of the state's KL terms whose cost does not grow with the data (see
  // GenerativeProblems::sample_transition_frames); data with fewer frames uses them all but
  // those where q_t(s) < GenerativeProblems::kThinningWeight, which are thinned. 512
  // bounds the weight solves' time and memory on long recordings for a prediction about as
  // good as with every frame.
  int transition_frames = 512;
  // Variational terms of states with q_t(s) below this are left out of the round's solve (see
  // ElboProblemOptions::min_state_weight); 0 keeps every term. Off by default: leaving terms
  // out saves time with four states but not with two, and costs prediction accuracy.
  double min_state_weight = 0.0;
  // > 0, after the one-state pre-fit: each state's transition weights get the prior
  // N(w_shared, sd^2 I) centred on the pre-fit's transition, which every frame trained (partial
  // pooling). Where a state has frames of its own the data outweigh it; elsewhere its network
  // stays near the shared one instead of extrapolating what it learnt from its own frames
  // (docs/model_selection.md). 0: no prior.
  double state_prior_sd = 1.0;
  StatePosterior state_posterior = kDefaultStatePosterior;  // fit --state-posterior
  StateSource states_from = StateSource::kData;              // fit --states-from
  // > 0: the expected length of a state's segments, in seconds (fit --segment-duration; needs
  // the data's frame rate): the state layer's sticky prior. 0: the data decide.
  double segment_duration = 0.0;
  // q(s) of the assigned state in the initial assignment. At the default the first rounds fit
  // every state's network to all frames a little, and with lags {1,2} the states then split
  // arbitrarily; near 1 (e.g. 0.999, with state_warmup_rounds 20) the states keep the regimes
  // that the dynamics tell apart, at the cost of a worse prediction.
  double initial_state_confidence = 0.9;
  int convergence_window = 5;        // rounds averaged by the convergence rule
  double elbo_tolerance = 1e-4;      // stop when the windowed mean ELBO per entry improves less
  double kl_weight = 1.0;            // beta on the KL terms (1 = the ELBO; the authors use 0.001)
  bool sampled_reconstruction = false;
  bool learn_initial_priors = false;  // see ElboProblemOptions
  double min_obs_sd = 1e-2;          // floor of the observation noise sd (normalised units)
  SolveStrategy strategy = SolveStrategy::kAlternating;
  NormalizationMode normalization = NormalizationMode::kChannelMeanGlobalScale;
  int num_threads = 1;
  uint64_t seed = 0;
  InitializationMethod initialization = InitializationMethod::kPca;  // fit --init
  StopRule stop = StopRule::kElbo;
  // Called after each round (progress display); may be empty.
  std::function<void(int round, const ElboTerms& terms, double seconds)> on_round;
  // Called after each good round of the fit proper (not the pre-fit) with its round number
  // (1 = the fit proper's first) and the model's parameters then; may be empty. It may throw to
  // end the fit (the exception propagates out of fit_model).
  std::function<void(int round, const GenerativeParams& params)> on_model;
  // Checkpoints (fit --checkpoint): the full state is written atomically to checkpoint_path
  // every checkpoint_every rounds (0: never on a schedule) and when *interrupt becomes non-zero
  // (set by a SIGINT/SIGTERM handler, checked at the end of each round; the fit then throws
  // FitInterrupted). Neither changes the result.
  std::string checkpoint_path;
  int checkpoint_every = 0;
  const volatile std::sig_atomic_t* interrupt = nullptr;
  // Continue this checkpoint's fit instead of starting afresh (same data and options; the
  // final model is then identical to an uninterrupted fit's with the same seed and threads).
  const FitCheckpoint* resume_from = nullptr;
  // The processes the fit is shared over (`mpirun -np N switchdyn fit`; null: this one alone):
  // each solves its share of the per-sequence variational problems and the model is the same
  // as one process's, bit for bit. Every rank must be given the same sequences and options;
  // only rank 0 writes checkpoints.
  const ProcessGroup* processes = nullptr;

  std::string describe() const;  // "key=value ..." for the model file
  // prefit_rounds, or the pre-fit's default where it is < 0.
  int prefit_rounds_used() const { return prefit_rounds >= 0 ? prefit_rounds : default_prefit_rounds(prefit); }
};

struct RoundRecord {
  int round = 0;
  ElboTerms terms;
  double obs_sd = 0.0;
  double seconds = 0.0;  // since the fit started
};

// StopRule::kValidation: the held-out one-step NRMSE % of the model after `rounds` rounds of
// the fit proper on the sequences' first parts (NaN where inference on the held-out ends failed).
struct ValidationCheck {
  int rounds = 0;
  double nrmse = 0.0;
};

// Time spent inside ceres::Solve by one kind of solve, from its Solver::Summary, summed over
// the solves (sub-problems solved in parallel add up: thread-seconds, not wall time). Where a
// fit's time goes, for the benchmark's --breakdown.
struct SolveTimes {
  int solves = 0;
  int iterations = 0;                // Levenberg-Marquardt iterations, accepted and rejected
  double total = 0.0;                // Summary::total_time_in_seconds
  double linear_solver = 0.0;        // forming and solving the normal equations
  double jacobian_evaluation = 0.0;  // residuals and Jacobians at accepted points
  double residual_evaluation = 0.0;  // residuals only, at candidate points
  SolveTimes& operator+=(const SolveTimes& other);
};

struct SolverTimes {
  SolveTimes variational;  // q(z) with the generative blocks held (split, inference, polish)
  SolveTimes generative;   // transition, switching and initial-prior weights with q(z) held
  SolveTimes joint;        // SolveStrategy::kJoint: everything in one problem
  SolverTimes& operator+=(const SolverTimes& other);
};

struct FitReport {
  int rounds = 0;
  bool converged = false;
  bool numerical_failure = false;  // stopped: the ELBO stayed non-finite; the model is the last good round's
  std::string stop_reason;         // why, when numerical_failure
  double seconds = 0.0;
  ElboTerms final_terms;
  std::vector<RoundRecord> history;
  // Under StopRule::kValidation (else empty / 0): each check, and the rounds of the fit proper
  // that the checks chose; `seconds` then counts the checks' fit too, `history` the final fit's.
  std::vector<ValidationCheck> validation;
  int validated_rounds = 0;
  // Of this run's rounds and polish, the pre-fit's included (not a resumed checkpoint's earlier
  // rounds; under kValidation the final fit's, not the checks').
  SolverTimes solver_times;

  std::string BriefReport() const;
};

// Everything a fit needs to continue exactly where it stopped.
struct FitCheckpoint {
  Model model;                                 // generative params (obs_sd too), normalisation, provenance
  std::vector<VariationalParams> posteriors;   // q(z) and q(s) of each training sequence
  std::vector<RoundRecord> history;            // the rounds done
  int next_round = 1;
  int failures = 0;                            // consecutive rounds rolled back
  std::string rng_state;                       // std::mt19937_64, then the normal distribution (operator<<)
  std::vector<double> trust_radii;             // Levenberg-Marquardt radii carried across rounds
  std::vector<double> last_good_radii;         // what the next rollback scales (trust_radii unless failures > 0)
  std::vector<double> transition_prior_centre;  // FitOptions::state_prior_sd's centre; empty: none
};

// Thrown by fit_model when options.interrupt was set; the checkpoint has been written, except
// where checkpoint_written() says not (StopRule::kValidation's checks write none).
class FitInterrupted : public std::runtime_error {
 public:
  FitInterrupted(const std::string& message, int round, bool checkpoint_written = true)
      : std::runtime_error(message), round_(round), checkpoint_written_(checkpoint_written) {}
  int round() const { return round_; }
  bool checkpoint_written() const { return checkpoint_written_; }

 private:
  int round_;
  bool checkpoint_written_;
};

struct FitResult {
  Model model;
  std::vector<VariationalParams> posteriors;  // of the training sequences
  FitReport report;
};

// Options of inference on new data (generative blocks held constant).
struct InferOptions {
  int max_rounds = 60;
  int min_rounds = 5;
  int iterations_per_round = 3;  // accepted steps per round (more do not improve the prediction)
  double min_state_weight = 0.0;  // as FitOptions::min_state_weight
  StatePosterior state_posterior = kDefaultStatePosterior;  // as FitOptions::state_posterior
  // Converged when the last 3 rounds gain no more than the 3 before (so at least 6 rounds): a
  // longer window costs rounds without changing the prediction.
  int convergence_window = 3;
  double elbo_tolerance = 1e-4;
  double kl_weight = 1.0;
  bool sampled_reconstruction = false;
  int num_threads = 1;
  uint64_t seed = 0;
  // Called after each round of infer_posteriors (progress display); may be empty.
  std::function<void(int round, const ElboTerms& terms, double seconds)> on_round;
};

// Checks that sequences agree in channels, are long enough for the lags and hold values within
// the supported range (value_range.h) (InputError).
void validate_training_data(const std::vector<Sequence>& sequences, const ModelConfig& config);

FitResult fit_model(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options);

// Whether fit_model gives the model a state layer, and the layer it fits to the normalised
// training data (deterministic for the options' seed).
bool uses_state_layer(const ModelConfig& config, const FitOptions& options);
ArHmmFit fit_state_layer(const std::vector<RowMatrix>& normalised, double frame_rate, const ModelConfig& config,
                         const FitOptions& options);

// Where inference on a normalised sequence starts (initial_posterior), with the model's state
// layer's evidence attached when it has one.
VariationalParams initial_model_posterior(const Model& model, const RowMatrix& normalised, bool causal = false);

// Posterior of each (normalised) sequence under the fixed model.
std::vector<VariationalParams> infer_posteriors(const Model& model, const std::vector<RowMatrix>& normalised,
                                                const InferOptions& options, FitReport* report = nullptr);

// Inference on the frames [first_free, end) of one sequence, frames before first_free held as
// they are in *posterior (used by the filtered protocol). Frames in the range are refined
// in place from their current values.
void refine_posterior_range(const Model& model, const RowMatrix& normalised, int first_free, int end,
                            const InferOptions& options, VariationalParams* posterior);

// Normalises sequences with the model's normalisation, checking the channels match and the values
// lie within the supported range (value_range.h), in their units and normalised.
std::vector<RowMatrix> normalise_for_model(const Model& model, const std::vector<Sequence>& sequences);

}  // namespace switchdyn
