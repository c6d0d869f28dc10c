#include "solvers/train/restarts.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "datasets/errors.h"
#include "solvers/infer/inference.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/evaluate/state_matching.h"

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

RestartCriterion parse_restart_criterion(const std::string& text) {
  if (text == "prediction") return RestartCriterion::kTrainingPrediction;
  if (text == "elbo") return RestartCriterion::kTrainingElbo;
  throw InputError("--restart-criterion: expected prediction or elbo, got '" + text + "'");
}

namespace {

// " v0 v1 - v3": one value per restart, "-" for a screened-out one.
void append_per_restart(const std::vector<double>& values, const std::vector<bool>& screened_out, const char* format,
                        std::ostringstream* out) {
  char text[64];
  for (size_t i = 0; i < values.size(); ++i) {
    if (screened_out[i]) {
      *out << " -";
    } else {
      std::snprintf(text, sizeof text, format, values[i]);
      *out << ' ' << text;
    }
  }
}

}  // namespace

std::string RestartReport::BriefReport() const {
  std::ostringstream out;
  char text[64];
  std::snprintf(text, sizeof text, "%.3f", elbos[best]);
  out << elbos.size() << " restarts (" << completed() << " run to the end, " << elbos.size() - completed()
      << " stopped early); kept seed " << seeds[best] << " (ELBO " << text;
  if (criterion == RestartCriterion::kTrainingPrediction) {
    std::snprintf(text, sizeof text, "%.4f", training_prediction_nrmse[best]);
    out << ", lowest training one-step NRMSE " << text << "%; of each:";
    append_per_restart(training_prediction_nrmse, screened_out, "%.4f", &out);
  } else {
    out << ", the best training ELBO";
  }
  out << ")";
  std::snprintf(text, sizeof text, "%.3f", elbo_spread());
  out << "; ELBO spread " << text << "; state agreement with the kept fit:";
  append_per_restart(state_agreement, screened_out, "%.3f", &out);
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

double training_prediction_nrmse(const Model& model, const std::vector<Sequence>& sequences, const FitOptions& options) {
  InferOptions infer;  // what `switchdyn infer` uses, with the fit's seed, threads and q(s)
  infer.seed = options.seed;
  infer.num_threads = options.num_threads;
  infer.state_posterior = options.state_posterior;
  return run_inference(model, sequences, PredictionProtocol::kSmoothed, infer).prediction_error.nrmse_percent();
}

FitResult fit_with_restarts(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options,
                            const RestartOptions& restarts, RestartReport* report) {
  RestartReport local;
  RestartReport& r = report ? *report : local;
  r = RestartReport{};
  r.criterion = restarts.criterion;
  const RestartScreening& screening = restarts.screening;
  std::vector<FitResult> fits;  // completed ones, by restart index (empty result when screened out)
  // The ELBO per entry per round of the completed fit with the best ELBO: the screening's bar,
  // whichever criterion keeps a fit.
  std::vector<double> best_trajectory;
  double best_elbo = -INFINITY, best_score = INFINITY;  // score: lower is better
  for (int i = 0; i < std::max(restarts.restarts, 1); ++i) {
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
      r.training_prediction_nrmse.push_back(std::nan(""));
      r.screened_out.push_back(true);
      continue;
    }
    const FitResult& fit = fits.back();
    const bool failed = fit.report.numerical_failure;
    r.elbos.push_back(failed ? -INFINITY : fit.report.final_terms.elbo());
    double scored = std::nan("");
    if (restarts.criterion == RestartCriterion::kTrainingPrediction && !failed) {
      try {
        scored = training_prediction_nrmse(fit.model, sequences, o);
      } catch (const std::runtime_error&) {
        // Its inference failed numerically: a model that cannot be scored is not kept.
      }
    }
    r.training_prediction_nrmse.push_back(scored);
    r.screened_out.push_back(false);
    if (r.elbos.back() > best_elbo) {
      best_elbo = r.elbos.back();
      best_trajectory = trajectory;  // what on_round saw: the ELBO per entry of each recorded round
    }
    const double score = restarts.criterion == RestartCriterion::kTrainingElbo ? -r.elbos.back()
                         : std::isnan(scored)                                  ? INFINITY
                                                                              : scored;
    if (i == 0 || score < best_score) {
      best_score = score;
      r.best = i;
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
