#include "solvers/train/stop_rules.h"

#include <algorithm>
#include <cmath>

namespace switchdyn {

// Stops when the mean ELBO per entry of the last `window` rounds is no better than that of
// the window before by more than the tolerance or than one standard error of the difference:
// the per-round ELBO is a noisy (reparameterised) estimate, and once the steps are smaller than
// that noise, more rounds only redraw it.
bool converged(const std::vector<RoundRecord>& history, const RoundSettings& settings) {
  const int n = static_cast<int>(history.size());
  const int w = settings.window;
  if (n < settings.min_rounds || n < 2 * w) return false;
  auto window_stats = [&](int end, double* mean, double* variance) {
    double sum = 0.0, sum_sq = 0.0;
    for (int i = end - w; i < end; ++i) {
      const double v = history[i].terms.elbo_per_entry();
      sum += v;
      sum_sq += v * v;
    }
    *mean = sum / w;
    *variance = w > 1 ? std::max(sum_sq / w - *mean * *mean, 0.0) * w / (w - 1) : 0.0;
  };
  double recent, recent_var, previous, previous_var;
  window_stats(n, &recent, &recent_var);
  window_stats(n - w, &previous, &previous_var);
  const double standard_error = std::sqrt((recent_var + previous_var) / w);
  return recent - previous < std::max(settings.tolerance * std::max(1.0, std::abs(recent)), standard_error);
}

// A round whose ELBO fell by more than kMaxElboDropPerEntry nats per observed entry below the
// round before: a step that blew a transition up while staying finite (in training; the
// convergence rule then sees only a wide window), or in inference a posterior step that did
// the same (inference then "converges" at the collapsed ELBO, with a worse prediction). Rolled
// back like a non-finite round. The per-round estimate's own noise is a small fraction of a
// nat per entry where the model fits, but grows with the ELBO's magnitude where it does not
// (inference on held-out data unlike the training data can start hundreds of nats per entry
// below zero and move by a large share of that from round to round). Hence a collapse is a drop of 5 nats per entry and
// of twice the last round's magnitude.
constexpr double kMaxElboDropPerEntry = 5.0;
bool collapsed(const std::vector<RoundRecord>& history, double elbo_before, const ElboTerms& now) {
  const double before = history.empty() ? elbo_before : history.back().terms.elbo_per_entry();
  return std::isfinite(before) && now.elbo_per_entry() < before - std::max(kMaxElboDropPerEntry, 2.0 * std::abs(before));
}

}  // namespace switchdyn
