#pragma once
// Data-driven initialisation, so that fits start near a good solution and agree across seeds:
//  1. emission W, b and latent means by PCA (EM-PCA when entries are missing);
//  2. a first state assignment by k-means on latent increments z_t - z_{t-1} (for motion, the
//     direction of movement is what tells states apart: the pendulum's swing direction);
//  3. per-state linear autoregressions fitted by weighted least squares, planted into the
//     transition network so that it starts as exactly that linear model;
//  4. switching logits from the assignment's transition counts.
// The random method (a baseline, to measure what the data-driven one buys) replaces 1 and 2 by a
// random emission (scaled to the data's variance) and a state drawn at random for each frame;
// 3 and 4 are the same.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "ceres_model/parameters.h"
#include "solvers/train/initialization_method.h"

namespace switchdyn {

struct InitializationOptions {
  InitializationMethod method = InitializationMethod::kPca;
  double min_obs_sd = 1e-2;  // floor of the observation noise sd, in normalised units
  int pca_iterations = 10;   // EM-PCA sweeps when entries are missing
  int kmeans_restarts = 5;
  int kmeans_iterations = 50;
  int regression_iterations = 20;  // hard-EM sweeps over per-state autoregressions after k-means
  // q(s) of the assigned state in the first assignment (the rest shared by the other states).
  // Near 1, each state's transition and the switching are fitted to the assignment alone (see
  // FitOptions::initial_state_confidence).
  double state_confidence = 0.9;
  // false: steps 2-4 are skipped (q(s) uniform, transitions and switching left as they are), for
  // a caller that assigns the states itself before anything reads them.
  bool initial_assignment = true;
};

// Fills params (already shaped by GenerativeParams::zeros) and one posterior per sequence.
void initialize_model(const std::vector<const RowMatrix*>& data, const InitializationOptions& options,
                      std::mt19937_64* rng, GenerativeParams* params, std::vector<VariationalParams>* posteriors);

// q(s) from a given assignment (per sequence, T x S posteriors, such as the state layer's),
// floored so that every state keeps 1 - confidence of the mass spread over the others, and the
// switching refitted to it as in initialize_model; the transitions are left as they are.
void assign_states(const std::vector<RowMatrix>& state_prob, double confidence, GenerativeParams* params,
                   std::vector<VariationalParams>* posteriors);

// Restarts the states from a given assignment: assign_states, and each state's transition
// refitted to it as in initialize_model.
void initialize_from_states(const std::vector<RowMatrix>& state_prob, double confidence, GenerativeParams* params,
                            std::vector<VariationalParams>* posteriors);

// Latent means and log-scales of new data under a fixed emission: per frame, the masked least
// squares projection onto W (ridge-regularised), and the posterior sd of a flat prior.
VariationalParams project_onto_emission(const GenerativeParams& params, const RowMatrix& data);

// Where to start inference: the projection of the data with its gaps filled channel by channel
// (linear interpolation, or holding the last value when causal: the filtered protocol may not
// look ahead). Projecting the gappy data itself would leave the latent directions that the
// missing channels carry at zero, far from any plausible pose.
VariationalParams initial_posterior(const GenerativeParams& params, const RowMatrix& data, bool causal = false);

// The pre-fits of FitOptions::prefit. Linear: the same model with each state's transition
// reduced to its linear part (L_l, c and the constant log sd of a network whose log-sd head has
// no weights), and the way back, which plants a fitted linear model into the network so that it
// computes exactly the same transition (PReLU slope 1, the gate at its initial bias). One state:
// the model with S = 1, its transition the regression of every frame's latent on its lags, and
// the way back, which copies the one-state fit into every state. Everything else is copied.
GenerativeParams linear_part_of(const GenerativeParams& params);
void plant_linear_transitions(const GenerativeParams& linear, GenerativeParams* params);
GenerativeParams one_state_part_of(const GenerativeParams& params, std::vector<VariationalParams>* posteriors);
void spread_one_state(const GenerativeParams& single, GenerativeParams* params);

}  // namespace switchdyn
