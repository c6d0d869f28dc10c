#include "solvers/restarts.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "solvers/metrics.h"
#include "solvers/state_matching.h"

namespace switchdyn {

double RestartReport::elbo_spread() const {
  double lo = INFINITY, hi = -INFINITY;
  for (size_t i = 0; i < elbos.size(); ++i) {
    if (screened_out[i]) continue;
    lo = std::min(lo, elbos[i]);
    hi = std::max(hi, elbos[i]);
  }
  return hi >= lo ? hi - lo : 0.0;
}

int RestartReport::completed() const {
  return static_cast<int>(std::count(screened_out.begin(), screened_out.end(), false));
}

std::string RestartReport::BriefReport() const {
  std::ostringstream out;
  char text[64];
  std::snprintf(text, sizeof text, "%.3f", elbos[best]);
  out << elbos.size() << " restarts (" << completed() << " run to the end, " << elbos.size() - completed()
      << " stopped early); kept seed " << seeds[best] << " (ELBO " << text << ")";
  std::snprintf(text, sizeof text, "%.3f", elbo_spread());
  out << "; ELBO spread " << text << "; state agreement with the kept fit:";
  for (size_t i = 0; i < state_agreement.size(); ++i) {
    if (screened_out[i]) {
      out << " -";
    } else {
      std::snprintf(text, sizeof text, " %.3f", state_agreement[i]);
      out << text;
    }
  }
  return out.str();
}

uint64_t restart_seed(uint64_t seed, int index) { return seed + static_cast<uint64_t>(index) * 1000003u; }

namespace {

// Thrown from the round callback to stop a restart that the screening rejects.
struct ScreenedOut {
  ElboTerms terms;
};

double windowed_elbo_per_entry(const std::vector<double>& per_round, int round, int window) {
  const int end = std::min<int>(round, per_round.size()), begin = std::max(0, end - window);
  double sum = 0.0;
  for (int r = begin; r < end; ++r) sum += per_round[r];
  return end > begin ? sum / (end - begin) : -INFINITY;
}

}  // namespace

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            int restarts, RestartReport* report, const RestartScreening& screening) {
  RestartReport local;
  RestartReport& r = report ? *report : local;
  r = RestartReport{};
  std::vector<FitResult> fits;  // completed ones, by restart index (empty result when screened out)
  std::vector<double> best_trajectory;  // ELBO per entry per round of the best completed fit
  double best_elbo = -INFINITY;
  for (int i = 0; i < std::max(restarts, 1); ++i) {
    FitOptions o = options;
    o.seed = restart_seed(options.seed, i);
    const int screen_at = best_trajectory.empty() || screening.round <= 0
                              ? 0
                              : std::min<int>(screening.round, best_trajectory.size());
    const double bar = windowed_elbo_per_entry(best_trajectory, screen_at, options.convergence_window) - screening.margin;
    std::vector<double> trajectory;
    o.on_round = [&](int round, const ElboTerms& terms, double seconds) {
      if (options.on_round) options.on_round(round, terms, seconds);
      trajectory.push_back(terms.elbo_per_entry());
      if (round == screen_at &&
          windowed_elbo_per_entry(trajectory, round, options.convergence_window) < bar) {
        throw ScreenedOut{terms};
      }
    };
    r.seeds.push_back(o.seed);
    try {
      fits.push_back(fit_model(sequences, config, o));
    } catch (const ScreenedOut& stop) {
      fits.emplace_back();
      r.elbos.push_back(stop.terms.elbo());
      r.screened_out.push_back(true);
      continue;
    }
    const FitResult& fit = fits.back();
    r.elbos.push_back(fit.report.numerical_failure ? -INFINITY : fit.report.final_terms.elbo());
    r.screened_out.push_back(false);
    if (r.elbos.back() > best_elbo) {
      best_elbo = r.elbos.back();
      r.best = i;
      best_trajectory = trajectory;  // what on_round saw: the ELBO per entry of each recorded round
    }
  }
  auto state_probs = [](const FitResult& fit) {
    std::vector<RowMatrix> out;
    for (const VariationalParams& q : fit.posteriors) out.push_back(q.state_prob);
    return out;
  };
  const std::vector<RowMatrix> kept = state_probs(fits[r.best]);
  for (size_t i = 0; i < fits.size(); ++i) {
    r.state_agreement.push_back(r.screened_out[i] ? std::nan("") : match_states(state_probs(fits[i]), kept).agreement);
  }
  return std::move(fits[r.best]);
}

}  // namespace switchdyn
