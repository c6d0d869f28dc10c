#pragma once
// Several independent fits (seeds seed, seed+1, ...), keeping the one with the best ELBO: the
// rounds reach different local optima from different draws, and the ELBO is the fit's own
// measure of which is better. The report says how much the restarts disagree.

#include <vector>

#include "solvers/fit.h"

namespace switchdyn {

struct RestartReport {
  std::vector<uint64_t> seeds;
  std::vector<double> elbos;        // final ELBO of each restart, in seed order
  int best = 0;                     // index of the kept restart
  // Agreement of each restart's most likely training states with the kept one's, after
  // matching states one-to-one (1 for the kept one).
  std::vector<double> state_agreement;

  double elbo_spread() const;  // max - min
  std::string BriefReport() const;
};

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            int restarts, RestartReport* report = nullptr);

}  // namespace switchdyn
