#pragma once
// The range of values the library computes with safely, and the checks that hold data to it.
//
// The rule. Every observed value is at most kMaxMagnitude (1e100) in magnitude, in the data's
// units and, for data given to a fitted model, in the model's normalised units too; and every
// channel of a training sequence either varies (its standard deviation) by at least kMinSpread
// (1e-100) or is constant. Data outside is an InputError naming the file, the channel and, for a
// value, the frame.
//
// Why these bounds. Inside them every square the library forms in the data's units (error sums
// of NRMSE, variances) lies within 1e-200..1e200, far from double's overflow at 1.8e308 and
// underflow at 2.2e-308 even when summed over billions of entries; the normalisation
// (normalization.h) is computed in units of each channel's magnitude, so a channel consistently
// in 1e90 or 1e-90 units fits exactly as in ordinary ones. And nothing real lies beyond: from the
// Planck length to the observable universe is 1e62, so a coordinate past 1e100 in any unit (or
// past 1e100 training spreads from the training mean) is a corrupt cell or a spike, not motion,
// and a channel varying by less than 1e-100 of its unit carries no motion either.

#include <vector>

#include "datasets/sequence.h"
#include "solvers/model/normalization.h"

namespace switchdyn {

constexpr double kMaxMagnitude = 1e100;
constexpr double kMinSpread = 1e-100;

// Every observed value of `s` at most kMaxMagnitude in magnitude.
void check_value_range(const Sequence& s);

// Every channel of `s` constant or varying by at least kMinSpread.
void check_channel_spread(const Sequence& s);

// `normalised` (s normalised by a model's normalisation) at most kMaxMagnitude in magnitude.
void check_normalised_range(const Sequence& s, const RowMatrix& normalised);

}  // namespace switchdyn
