#include "solvers/restarts.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "solvers/metrics.h"

namespace switchdyn {

double RestartReport::elbo_spread() const {
  if (elbos.empty()) return 0.0;
  return *std::max_element(elbos.begin(), elbos.end()) - *std::min_element(elbos.begin(), elbos.end());
}

std::string RestartReport::BriefReport() const {
  std::ostringstream out;
  out << elbos.size() << " restarts, kept seed " << seeds[best] << " (ELBO " << elbos[best] << "); ELBO spread "
      << elbo_spread() << "; state agreement with the kept fit:";
  for (size_t i = 0; i < state_agreement.size(); ++i) {
    char text[32];
    std::snprintf(text, sizeof text, " %.3f", state_agreement[i]);
    out << text;
  }
  return out.str();
}

namespace {

std::vector<int> training_states(const FitResult& fit) {
  std::vector<int> states;
  for (const VariationalParams& q : fit.posteriors) {
    const std::vector<int> s = most_likely_states(q.state_prob);
    states.insert(states.end(), s.begin(), s.end());
  }
  return states;
}

}  // namespace

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            int restarts, RestartReport* report) {
  RestartReport local;
  RestartReport& r = report ? *report : local;
  r = RestartReport{};
  std::vector<FitResult> fits;
  for (int i = 0; i < std::max(restarts, 1); ++i) {
    FitOptions o = options;
    o.seed = options.seed + static_cast<uint64_t>(i);
    fits.push_back(fit_model(sequences, config, o));
    r.seeds.push_back(o.seed);
    r.elbos.push_back(fits.back().report.final_terms.elbo());
  }
  r.best = static_cast<int>(std::max_element(r.elbos.begin(), r.elbos.end()) - r.elbos.begin());
  const std::vector<int> kept = training_states(fits[r.best]);
  for (const FitResult& fit : fits) {
    r.state_agreement.push_back(matched_accuracy(training_states(fit), kept, config.num_states, config.num_states));
  }
  return std::move(fits[r.best]);
}

}  // namespace switchdyn
