#pragma once
// How the states are used, printed after `fit` and `segment`: no state collapses unseen.

#include <vector>

#include "ceres_model/parameters.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/infer/segment.h"

namespace switchdyn {

// Every state has a row, used or not; an unused one is also named on a line of its own so that
// a state the fit never uses cannot be missed.
void print_state_summary(const std::vector<StateSummary>& summary, double frame_rate);

// The table above for the most likely state of each frame of the posteriors.
void print_state_usage(const std::vector<VariationalParams>& posteriors, int num_states, double frame_rate);

}  // namespace switchdyn
