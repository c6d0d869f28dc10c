#pragma once
// Generation and long-horizon forecasting by rolling the learned dynamics forward:
// z_t ~ N(mu_{s_t}(z_{t-lags}), sd_{s_t}^2), s_t ~ p(s_t | s_{t-1}, z_{t-1}), x_t = W z_t + b.
// The paper's state-specific trajectories (Fig. 4/6) hold s_t fixed.

#include <cstdint>
#include <vector>

#include "ceres_model/parameters.h"

namespace switchdyn {

struct GenerateOptions {
  int steps = 100;
  int fixed_state = -1;  // -1: the states switch by the learned transition model
  int samples = 0;       // sampled paths beside the mean path
  uint64_t seed = 0;
};

struct GeneratedPaths {
  // The mean path: z_t = sum_s w_t(s) mu_s(z_{t-lags}), with w_t the state distribution carried
  // forward through p(s_t | s_{t-1}, z_{t-1}) (one-hot for a fixed state); state = argmax w_t.
  RowMatrix mean_latents;  // steps x K
  std::vector<int> mean_states;
  std::vector<RowMatrix> sample_latents;  // per sampled path, steps x K
  std::vector<std::vector<int>> sample_states;
};

// context: at least max(lags) latent rows; the roll continues after its last row, from the state
// distribution last_state_prob at that row.
GeneratedPaths roll_dynamics(const GenerativeParams& params, const RowMatrix& context, const Eigen::VectorXd& last_state_prob,
                             const GenerateOptions& options);

// W z_t + b for each row (normalised data units).
RowMatrix latents_to_frames(const GenerativeParams& params, const RowMatrix& latents);

// Forecast of the next `steps` frames after the context, in normalised units: mean and sd over
// sampled paths (sd includes the observation noise).
struct Forecast {
  RowMatrix mean, sd;       // steps x D
  std::vector<int> states;  // most frequent state per step over the samples
};
Forecast forecast_from(const GenerativeParams& params, const RowMatrix& context, const Eigen::VectorXd& last_state_prob,
                       int steps, int samples, uint64_t seed);

// Residual carry for a forecast (normalised units): each channel observed in the last context
// frame keeps its residual there, last_frame - last_reconstruction, added to every step, and
// that residual drifts as the fit measured: variance (h + 1) carry_sd^2 added at step h (a
// random walk of steps carry_sd; an empty carry_sd, from a version-1 model, adds none).
void carry_forecast_residual(const Eigen::RowVectorXd& last_frame, const Eigen::RowVectorXd& last_reconstruction,
                             const Eigen::VectorXd& carry_sd, Forecast* forecast);

}  // namespace switchdyn
