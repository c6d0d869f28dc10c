#include "solvers/evaluate/fill_combination.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

#include <Eigen/LU>

namespace switchdyn {
namespace {

size_t bin_of(double length, const std::vector<double>& upper_lengths) {
  size_t b = 0;
  while (b < upper_lengths.size() && length >= upper_lengths[b]) ++b;
  return b;
}

// min |F w - y|^2 subject to w >= 0, sum w = 1: the equality-constrained solution on the active
// candidates (KKT system), the most negative weight dropped until none is.
Eigen::VectorXd simplex_least_squares(const Eigen::MatrixXd& gram, const Eigen::VectorXd& cross) {
  const long n = gram.rows();
  std::vector<long> active(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) active[static_cast<size_t>(i)] = i;
  const double ridge = 1e-9 * std::max(1e-300, gram.diagonal().maxCoeff());
  while (true) {
    const long k = static_cast<long>(active.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(k + 1, k + 1);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
    for (long i = 0; i < k; ++i) {
      for (long j = 0; j < k; ++j) kkt(i, j) = gram(active[i], active[j]);
      kkt(i, i) += ridge;
      kkt(i, k) = kkt(k, i) = 1.0;
      rhs(i) = cross(active[i]);
    }
    rhs(k) = 1.0;
    const Eigen::VectorXd solution = kkt.fullPivLu().solve(rhs);
    long worst = -1;
    for (long i = 0; i < k; ++i) {
      if (solution(i) < 0 && (worst < 0 || solution(i) < solution(worst))) worst = i;
    }
    if (worst < 0 || k == 1) {
      Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
      for (long i = 0; i < k; ++i) w(active[i]) = std::max(0.0, solution(i));
      return w / w.sum();
    }
    active.erase(active.begin() + worst);
  }
}

}  // namespace

RowMatrix missing_run_lengths(const RowMatrix& data) {
  RowMatrix lengths = RowMatrix::Zero(data.rows(), data.cols());
  for (long c = 0; c < data.cols(); ++c) {
    for (long t = 0; t < data.rows();) {
      if (!std::isnan(data(t, c))) { ++t; continue; }
      const long first = t;
      while (t < data.rows() && std::isnan(data(t, c))) ++t;
      lengths.col(c).segment(first, t - first).setConstant(static_cast<double>(t - first));
    }
  }
  return lengths;
}

std::string GapLengthBin::label() const {
  char text[48];
  std::snprintf(text, sizeof text, "%g-%g s", from_s, to_s);
  return text;
}

RowMatrix truth_in_gap_bin(const RowMatrix& truth, const RowMatrix& gappy, double frame_rate, const GapLengthBin& bin) {
  const RowMatrix seconds = missing_run_lengths(gappy) / frame_rate;
  const bool last = bin.to_s == std::end(kGapLengthBins)[-1].to_s;
  const double upper = last ? std::nextafter(bin.to_s, 1e300) : bin.to_s;
  const auto inside = (seconds.array() >= bin.from_s) && (seconds.array() < upper);
  return inside.select(truth, RowMatrix::Constant(truth.rows(), truth.cols(), std::nan("")));
}

RowMatrix bridge_variance(const RowMatrix& data) {
  RowMatrix bridge = RowMatrix::Zero(data.rows(), data.cols());
  const long frames = data.rows();
  for (long c = 0; c < data.cols(); ++c) {
    for (long t = 0; t < frames;) {
      if (!std::isnan(data(t, c))) { ++t; continue; }
      const long first = t;
      while (t < frames && std::isnan(data(t, c))) ++t;
      const bool before = first > 0, after = t < frames;
      for (long i = first; i < t; ++i) {
        const double a = static_cast<double>(i - first + 1), b = static_cast<double>(t - i);
        bridge(i, c) = before && after ? a * b / (a + b) : before ? a : after ? b : static_cast<double>(t - first);
      }
    }
  }
  return bridge;
}

namespace {

// The validation entries of one gap-length bin: each row the active candidates' fills of one
// entry, beside its true value.
struct BinEntries {
  std::vector<Eigen::VectorXd> fills;
  std::vector<double> truth;
  void add(const Eigen::VectorXd& f, double y) { fills.push_back(f), truth.push_back(y); }
};

// The weights minimise the absolute error (iteratively reweighted least squares; residuals below
// kAbsoluteLossFloor times their median count as that): under squared error the few validation
// gaps where the best fill fails outright (the validation copy misses twice the markers the real
// data does) pull the weights towards fills that are worse everywhere else (85_02, hiding seeds
// 0-9: 23.0 mm median with squared error, 15.2 with absolute; rolling 22.2 and 23.2; HDM05 8.3
// and 7.1; docs/results.md).
// And a candidate whose mean absolute validation error is more than kClearLead times the best
// candidate's takes no weight: a fill several times worse than the leader only hedges against
// the leader's validation outliers (85_02 15.2 -> 14.5 mm; a lead of 1.5 gave 12.2 there but
// 26.0 on rolling at 1.25, a lead of 2 sits where both are flat).
constexpr double kClearLead = 2.0;
constexpr int kReweightingRounds = 20;
constexpr double kAbsoluteLossFloor = 1e-3;

// Weights over the candidates of `entries` (one per candidate, summing to one): the clear leader's
// rule above, then least absolute error over the simplex.
Eigen::VectorXd robust_simplex_weights(const BinEntries& entries, long candidates) {
  const size_t m = entries.truth.size();
  if (m == 0) return Eigen::VectorXd::Unit(candidates, 0);
  Eigen::VectorXd mean_abs = Eigen::VectorXd::Zero(candidates);
  for (size_t e = 0; e < m; ++e) mean_abs += (entries.fills[e].array() - entries.truth[e]).abs().matrix();
  const double best = mean_abs.minCoeff();
  std::vector<long> kept;
  for (long i = 0; i < candidates; ++i) {
    if (mean_abs(i) <= kClearLead * best) kept.push_back(i);
  }
  const long k = static_cast<long>(kept.size());
  std::vector<double> entry_weight(m, 1.0);
  Eigen::VectorXd sub;
  for (int round = 0; round < kReweightingRounds; ++round) {
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd cross = Eigen::VectorXd::Zero(k), f(k);
    for (size_t e = 0; e < m; ++e) {
      for (long i = 0; i < k; ++i) f(i) = entries.fills[e](kept[i]);
      gram += entry_weight[e] * f * f.transpose();
      cross += entry_weight[e] * entries.truth[e] * f;
    }
    sub = simplex_least_squares(gram, cross);
    // IRLS for the absolute error: each entry weighted by 1 / max(|residual|, floor).
    std::vector<double> residual(m);
    for (size_t e = 0; e < m; ++e) {
      double fit = 0;
      for (long i = 0; i < k; ++i) fit += sub(i) * entries.fills[e](kept[i]);
      residual[e] = std::abs(fit - entries.truth[e]);
    }
    std::vector<double> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(m / 2), sorted.end());
    const double floor = std::max(1e-12, kAbsoluteLossFloor * sorted[m / 2]);
    for (size_t e = 0; e < m; ++e) entry_weight[e] = floor / std::max(residual[e], floor);
  }
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(candidates);
  for (long i = 0; i < k; ++i) weights(kept[i]) = sub(i);
  return weights;
}

}  // namespace

FillWeights fit_fill_weights(const RowMatrix& truth, const RowMatrix& gappy, const std::vector<RowMatrix>& candidates,
                             std::vector<double> upper_lengths, long min_entries) {
  if (candidates.empty()) throw std::invalid_argument("fit_fill_weights: no candidates");
  for (const RowMatrix& candidate : candidates) {
    if (candidate.rows() != truth.rows() || candidate.cols() != truth.cols() || gappy.rows() != truth.rows() ||
        gappy.cols() != truth.cols()) {
      throw std::invalid_argument("fit_fill_weights: the truth, the gappy data and every candidate must have the same shape");
    }
  }
  const long n = static_cast<long>(candidates.size());
  const size_t bins = upper_lengths.size() + 1;
  const RowMatrix lengths = missing_run_lengths(gappy), bridge = bridge_variance(gappy);
  // A candidate without a value on most validation entries (a fill from the other markers where
  // the markers are few) takes no weight; the others are fitted where all of them have one.
  std::vector<long> finite(static_cast<size_t>(n), 0);
  long entries = 0;
  for (long t = 0; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      if (std::isnan(truth(t, c))) continue;
      ++entries;
      for (long i = 0; i < n; ++i) finite[static_cast<size_t>(i)] += std::isfinite(candidates[static_cast<size_t>(i)](t, c));
    }
  }
  std::vector<long> on;  // the active candidates
  for (long i = 0; i < n; ++i) {
    if (entries > 0 && 2 * finite[static_cast<size_t>(i)] >= entries) on.push_back(i);
  }
  const long k = static_cast<long>(on.size());
  // Per bin (and pooled, last): the active candidates' fills where all of them have one.
  std::vector<BinEntries> per_bin(bins + 1);
  Eigen::VectorXd f(k);
  for (long t = 0; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      if (std::isnan(truth(t, c))) continue;
      bool usable = true;
      for (long i = 0; i < k; ++i) {
        f(i) = candidates[static_cast<size_t>(on[i])](t, c);
        usable = usable && std::isfinite(f(i));
      }
      if (!usable) continue;
      per_bin[bin_of(lengths(t, c), upper_lengths)].add(f, truth(t, c));
      per_bin[bins].add(f, truth(t, c));
    }
  }
  FillWeights w;
  w.upper_lengths = std::move(upper_lengths);
  w.validation_entries = static_cast<long>(per_bin[bins].truth.size());
  auto solve = [&](size_t b) {  // over the active candidates alone
    const Eigen::VectorXd sub = robust_simplex_weights(per_bin[b], k);
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(n);
    for (long i = 0; i < k; ++i) weights(on[i]) = sub(i);
    return weights;
  };
  // Without validation entries, all the weight on the first candidate.
  const Eigen::VectorXd pooled = w.validation_entries > 0 && k > 0 ? solve(bins) : Eigen::VectorXd::Unit(n, 0);
  for (size_t b = 0; b < bins; ++b) {
    w.weights.push_back(static_cast<long>(per_bin[b].truth.size()) >= min_entries && k > 0 ? solve(b) : pooled);
  }
  std::vector<bool> active(static_cast<size_t>(n), false);
  for (long i : on) active[static_cast<size_t>(i)] = true;
  // The average's squared error per unit of bridge variance, per bin (pooled where thin).
  std::vector<double> squared(bins + 1, 0.0), per_bridge(bins + 1, 0.0);
  std::vector<long> used(bins + 1, 0);
  for (long t = 0; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      if (std::isnan(truth(t, c))) continue;
      double mean = 0;
      const size_t b = bin_of(lengths(t, c), w.upper_lengths);
      bool usable = true;
      for (long i = 0; i < n; ++i) {
        if (!active[static_cast<size_t>(i)]) continue;
        const double v = candidates[static_cast<size_t>(i)](t, c);
        usable = usable && std::isfinite(v);
        mean += w.weights[b](i) * v;
      }
      if (!usable) continue;
      for (size_t k : {b, bins}) {
        squared[k] += (mean - truth(t, c)) * (mean - truth(t, c));
        per_bridge[k] += bridge(t, c);
        ++used[k];
      }
    }
  }
  for (size_t b = 0; b < bins; ++b) {
    const size_t k = used[b] >= min_entries ? b : bins;
    w.error_per_bridge.push_back(per_bridge[k] > 0 ? squared[k] / per_bridge[k] : 0.0);
  }
  return w;
}

CombinedFill combine_fills(const RowMatrix& data, const std::vector<RowMatrix>& candidates, const FillWeights& weights) {
  CombinedFill out{data, RowMatrix::Zero(data.rows(), data.cols())};
  const RowMatrix lengths = missing_run_lengths(data), bridge = bridge_variance(data);
  for (long t = 0; t < data.rows(); ++t) {
    for (long c = 0; c < data.cols(); ++c) {
      if (!std::isnan(data(t, c))) continue;
      const size_t b = bin_of(lengths(t, c), weights.upper_lengths);
      double sum = 0, weight = 0;
      for (size_t i = 0; i < candidates.size(); ++i) {
        const double v = candidates[i](t, c);
        if (!std::isfinite(v)) continue;
        sum += weights.weights[b](static_cast<long>(i)) * v;
        weight += weights.weights[b](static_cast<long>(i));
      }
      if (weight > 0) {
        out.mean(t, c) = sum / weight;
      } else {  // every candidate with weight left it: the plain mean of those that filled it
        long filled = 0;
        for (const RowMatrix& candidate : candidates) {
          if (std::isfinite(candidate(t, c))) sum += candidate(t, c), ++filled;
        }
        if (filled) out.mean(t, c) = sum / static_cast<double>(filled);
      }
      out.sd(t, c) = std::sqrt(weights.error_per_bridge[b] * bridge(t, c));
    }
  }
  return out;
}

}  // namespace switchdyn
