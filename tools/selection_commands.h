#pragma once
// Choosing a model and comparing fits: `select` (fit a grid of S, K and lags, score each on
// held-out data, recommend one) and `compare-states` (align the state labels of two fits).

#include <string>
#include <vector>

namespace switchdyn {

int run_select(const std::vector<std::string>& args);
int run_compare_states(const std::vector<std::string>& args);

}  // namespace switchdyn
