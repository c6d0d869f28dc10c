#pragma once
// Several independent fits from different seeds, keeping the one with the best training ELBO:
// the rounds reach different local optima from different draws, and the ELBO is the fit's own
// measure of which is better. Restarts that are clearly behind early on are stopped there
// (screening), so that most of the time goes to the promising ones. The report says how much
// the restarts disagree.

#include <cstdint>
#include <string>
#include <vector>

#include "solvers/fit.h"

namespace switchdyn {

struct RestartScreening {
  // At this round (or the kept fit's last, if it stopped sooner) a restart whose ELBO per
  // observed entry, averaged over the last convergence_window rounds, is below the best
  // completed fit's at the same round by more than `margin` is stopped. 0 rounds: never.
  int round = 20;
  double margin = 0.05;  // nats per observed entry
};

struct RestartReport {
  std::vector<uint64_t> seeds;
  std::vector<double> elbos;        // final ELBO of each restart (at the stop, when screened out)
  std::vector<bool> screened_out;   // stopped early by the screening
  int best = 0;                     // index of the kept restart
  // Agreement of each completed restart's most likely training states with the kept one's,
  // after matching states one-to-one (1 for the kept one; NaN for a screened-out one).
  std::vector<double> state_agreement;

  double elbo_spread() const;  // max - min over the completed restarts
  int completed() const;
  std::string BriefReport() const;
};

// Seed of restart `index` of a fit with seed `seed`: seed itself for the first, then spaced so
// that the restarts of nearby seeds (0, 1, 2, ...) never share a draw.
uint64_t restart_seed(uint64_t seed, int index);

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            int restarts, RestartReport* report = nullptr,
                            const RestartScreening& screening = RestartScreening{});

}  // namespace switchdyn
