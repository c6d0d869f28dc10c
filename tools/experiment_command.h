#pragma once
// `switchdyn experiment --config FILE --out DIR`: the paper's tables in one command. For each
// dataset of the config, the full model, its ablations (no switching, lags {1}), the linear
// baselines (recurrent SLDS-like and plain SLDS-like) over several seeds, beside persistence;
// test NRMSE (median and range), fit time, and for labelled data segmentation accuracy and
// NMI; for datasets with hidden entries, imputation against linear and cubic-spline filling.

#include <string>
#include <vector>

namespace switchdyn {

int run_experiment(const std::vector<std::string>& args);

}  // namespace switchdyn
