#pragma once
// A one-step forecast whose dynamics are learnt on the recording itself, as it is predicted,
// in the fitted model's latent coordinates. Why: on a recording the fit never saw (the rest of
// a long recording, another subject), the fitted dynamics do not carry over — measured on the
// long recordings of docs/results.md, not even linear dynamics of the latents' increments
// fitted to the training posteriors beat constant velocity on the held-out part — so the
// dynamics must be re-learnt where the forecast is made. What the fit contributes is the
// latent space: the emission's K directions, in which a few coefficients describe how the
// whole body's motion continues.
//
// Two members, averaged by their evidence on the frames before t (dynamic model averaging,
// Raftery, Karny & Ettler 2010: weights proportional to each one's Gaussian predictive
// likelihood, discounted by `forgetting` per frame):
// - fast: with m_s the projection of frame s onto the emission (least squares, the causal
//   hold-last fill where entries are missing) and r_s = x_s - (W m_s + b) what the emission
//   cannot represent,
//     x^_t = x_{t-1} + W dm^_t + dr^_t,
//     dm^_t = A_t [dm_{t-1}; dm_{t-2}]       (dm_s = m_s - m_{s-1}; A_t: K x 2K),
//     dr^_t = rho1_t dr_{t-1} + rho2_t dr_{t-2} (per channel; rho pooled over the channels),
//   A_t and rho_t the ridge regressions of each increment on the two before it over the frames
//   before t, each frame's terms discounted by `forgetting` per frame (recursive least squares
//   with exponential forgetting; Ljung & Söderström 1983), A_t shrunk towards one AR(2) shared
//   by the latents. Constant velocity until the regressions have a frame.
// - stable: x^_t = x_{t-1} + a1 dx_{t-1} + a2 dx_{t-2}, one AR(2) of every channel's
//   increments over all the frames before t, with a prior of `prior_frames` frames at a = 0
//   (no change). Why: on recordings whose increments are nearly unpredictable (a random walk
//   from frame to frame; the CMU 49 AMC rows of docs/results.md) the K x 2K coefficients learnt
//   from a few frames cost more than they explain (6-18% behind persistence there), while two
//   coefficients for the whole body are learnt in a few frames.
// Each member's sd is each channel's discounted rms of its own errors, shrunk towards the rms
// over all channels; the average's sd is that of the weighted mixture.
#include "ceres_model/parameters.h"
#include "datasets/sequence.h"

namespace switchdyn {

struct AdaptiveForecastOptions {
  double forgetting = 0.95;  // a frame's weight one frame later: about the last 20 frames count
  double ridge = 0.05;       // shrinkage, relative to the mean diagonal of the normal equations
  double prior_frames = 10;  // the stable member's prior of no change, in frames
};

struct AdaptiveForecast {
  RowMatrix mean;  // T x D, normalised units; rows < first_row: NaN
  RowMatrix sd;    // T x D
};

// `normalised` is T x D in the model's normalised units (NaN: missing). Rows >= max(first_row, 1)
// are predicted: row 1 repeats row 0; rows 2 and 3 are averages of constant velocity (fast)
// and persistence (stable), there being no increments to regress yet.
AdaptiveForecast adaptive_forecast(const GenerativeParams& params, const RowMatrix& normalised, int first_row,
                                   const AdaptiveForecastOptions& options = AdaptiveForecastOptions());

}  // namespace switchdyn
