#pragma once
// Baselines for filling missing entries channel by channel from the same channel's observed
// values: linear interpolation and a natural cubic spline through all observed samples. Before
// the first and after the last observed sample the nearest observed value is held. A channel
// with no observed value stays missing.

#include "datasets/sequence.h"

namespace switchdyn {

RowMatrix fill_linear(const RowMatrix& data);
RowMatrix fill_cubic_spline(const RowMatrix& data);
// Causal: each missing entry takes the channel's last observed value (the next one before any).
RowMatrix fill_hold_last(const RowMatrix& data);

}  // namespace switchdyn
