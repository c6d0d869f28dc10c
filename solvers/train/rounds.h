// The alternating stochastic rounds that fitting and inference share (internal to the library):
// what a run of rounds is asked to do, and the loop itself. fit_model and the inference entry
// points of fit.h set these up; nothing outside solvers/ includes this header.
#ifndef SWITCHDYN_SOLVERS_TRAIN_ROUNDS_H_
#define SWITCHDYN_SOLVERS_TRAIN_ROUNDS_H_

#include <csignal>
#include <functional>
#include <random>
#include <vector>

#include "solvers/runtime/distributed.h"
#include "solvers/train/checkpoint.h"
#include "solvers/train/fit.h"

namespace switchdyn {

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
  // Training only: the processes the per-sequence variational solves are shared over (null:
  // this one). Every rank runs the rest of a round on the same numbers (see SplitSolver).
  const ProcessGroup* processes = nullptr;
};

struct RangeOfFrames {
  int first_free, end;
};

// Runs rounds until the stop rule or settings.max_rounds: each draws reparameterisation noise,
// updates q(s) in closed form, solves the variational problems and (training) the generative
// ones. Rounds that fail numerically or collapse are rolled back. Leaves *params (training) and
// *posteriors at the result.
FitReport run_rounds(const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors);

std::vector<const RowMatrix*> pointers(const std::vector<RowMatrix>& data);

}  // namespace switchdyn

#endif  // SWITCHDYN_SOLVERS_TRAIN_ROUNDS_H_
