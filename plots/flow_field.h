#pragma once
// The state-specific flow field of a fitted model (the paper's Fig. 2): for each discrete
// state s, where its mean transition mu_s takes a point in one step, on a grid over the region
// the data's latent path covers, and trajectories rolled out with s held fixed.
//
// With lags {1} a grid point z is the whole history. With longer lags the older latents
// z_{t-l} are not free: each grid point borrows the history of the nearest point of the data's
// latent path, translated so that its latest latent sits on the grid point. The flow thus
// shows what each state does at the data's own velocities, which is what a lagged model can
// be asked about.
//
// Points are shown in data space (W z + b, back in the data's units) when the data has two
// channels (the pendulum's bob position), else in latent space when K = 2.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "solvers/model/model.h"

namespace switchdyn {

struct FlowFieldOptions {
  int grid = 13;            // points per side of the grid
  int rollout_steps = 15;   // steps of each roll-out
  int num_rollouts = 2;     // roll-outs per state, started at evenly spaced frames of the data
  double margin = 0.1;      // grid extends beyond the data's latent range by this fraction
};

struct StateFlow {
  std::vector<Eigen::Vector2d> from, to;           // one step of mu_s, in the shown space
  std::vector<std::vector<Eigen::Vector2d>> rollouts;
};

struct FlowField {
  bool data_space = false;                 // false: latent space (z0, z1)
  std::vector<std::string> axis_names;     // two names
  std::vector<Eigen::Vector2d> data_path;  // the data's latent path in the shown space
  std::vector<StateFlow> states;
};

// latent_means: T x K posterior means of one sequence (normalised units, as latents.csv has
// them). InputError when neither space is 2-D or the path is shorter than the lags.
FlowField compute_flow_field(const Model& model, const RowMatrix& latent_means, const FlowFieldOptions& options = {});

}  // namespace switchdyn
