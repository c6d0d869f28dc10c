#pragma once
// Online combination of one-step forecasts of the same sequence (after Bates & Granger, 1969):
// at frame t each forecaster's weight is inversely proportional to the square of its discounted
// mean squared error over the frames before t, so the combination follows whichever forecaster has
// predicted this sequence best lately, and uses nothing from frame t on (a causal one-step
// forecast, like its inputs). What it is for: a model's forecast of a recording unlike its
// training data (poses its emission cannot represent, latents far outside the range it learnt
// its dynamics on) can be worse than repeating the last frame; combined with persistence and
// constant velocity it falls back to them there and keeps the model where the model is better.

#include <Eigen/Core>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct CombinationOptions {
  // Weight of a frame's error one frame later: 0.9 remembers about the last ten frames.
  double discount = 0.9;
  // Weights proportional to the discounted error to the power -exponent. 1 is Bates and
  // Granger's; it still gives a clearly worse forecaster a noticeable share of the weight, which
  // costs accuracy where the model is much better than the trivial forecasters; 2 leaves such a
  // forecaster little. (Measurements: docs/design_measurements.md.)
  double exponent = 2.0;
};

struct CombinedForecast {
  RowMatrix mean;           // T x D; rows < first_row: the first forecaster's
  RowMatrix sd;             // T x D, of the mixture (below); rows < first_row: the first forecaster's
  Eigen::MatrixXd weights;  // T x F, each frame's weight of each forecaster (rows < first_row: 0)
  // Mean over rows >= first_row of each forecaster's weight.
  Eigen::VectorXd mean_weights() const;
};

// forecasts[f] and sds[f] are T x D one-step forecasts of `data` in its units; sds[f] may be
// null: that forecaster's sd is then its own discounted rms error per channel (the first
// forecaster's sd until the channel has an error to measure). A frame's error of a forecaster
// is its mean squared error over the entries of the frame that are observed and that every
// forecaster predicts (finite); frames without one leave the errors as they are. Before any
// error is measured the combination is the first forecaster (equal weights cost a short
// sequence dearly: on its first frames a poor forecaster's share of the weight can dominate the
// whole sequence's error); one whose discounted error is 0 takes all the weight (shared with any other at 0). An entry that some forecaster leaves NaN is combined from
// the others, reweighted. The sd is that of the weighted mixture of N(forecast_f, sd_f^2):
// sqrt(sum_f w_f (sd_f^2 + (forecast_f - mean)^2)).
CombinedForecast combine_forecasts(const RowMatrix& data, const std::vector<const RowMatrix*>& forecasts,
                                   const std::vector<const RowMatrix*>& sds, int first_row,
                                   const CombinationOptions& options = CombinationOptions());

}  // namespace switchdyn
