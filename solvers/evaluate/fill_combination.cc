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

FillWeights fit_fill_weights(const RowMatrix& truth, const RowMatrix& gappy, const std::vector<RowMatrix>& candidates,
                             std::vector<double> upper_lengths, long min_entries) {
  if (candidates.empty()) throw std::invalid_argument("fit_fill_weights: no candidates");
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
  std::vector<bool> active(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) active[static_cast<size_t>(i)] = 2 * finite[static_cast<size_t>(i)] >= entries && entries > 0;
  // Per bin (and pooled, last): the Gram matrix of the candidates' fills and their products with
  // the truth (inactive candidates' rows left zero).
  std::vector<Eigen::MatrixXd> gram(bins + 1, Eigen::MatrixXd::Zero(n, n));
  std::vector<Eigen::VectorXd> cross(bins + 1, Eigen::VectorXd::Zero(n));
  std::vector<long> count(bins + 1, 0);
  Eigen::VectorXd f(n);
  for (long t = 0; t < truth.rows(); ++t) {
    for (long c = 0; c < truth.cols(); ++c) {
      if (std::isnan(truth(t, c))) continue;
      bool usable = true;
      for (long i = 0; i < n; ++i) {
        f(i) = active[static_cast<size_t>(i)] ? candidates[static_cast<size_t>(i)](t, c) : 0.0;
        usable = usable && std::isfinite(f(i));
      }
      if (!usable) continue;
      for (size_t b : {bin_of(lengths(t, c), upper_lengths), bins}) {
        gram[b] += f * f.transpose();
        cross[b] += f * truth(t, c);
        ++count[b];
      }
    }
  }
  FillWeights w;
  w.upper_lengths = std::move(upper_lengths);
  w.validation_entries = count[bins];
  // Without validation entries, all the weight on the first candidate.
  const Eigen::VectorXd first = Eigen::VectorXd::Unit(n, 0);
  std::vector<long> on;
  for (long i = 0; i < n; ++i) {
    if (active[static_cast<size_t>(i)]) on.push_back(i);
  }
  auto solve = [&](size_t b) {  // over the active candidates alone
    const long k = static_cast<long>(on.size());
    Eigen::MatrixXd g(k, k);
    Eigen::VectorXd x(k);
    for (long i = 0; i < k; ++i) {
      x(i) = cross[b](on[i]);
      for (long j = 0; j < k; ++j) g(i, j) = gram[b](on[i], on[j]);
    }
    const Eigen::VectorXd sub = simplex_least_squares(g, x);
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(n);
    for (long i = 0; i < k; ++i) weights(on[i]) = sub(i);
    return weights;
  };
  const Eigen::VectorXd pooled = count[bins] > 0 && !on.empty() ? solve(bins) : first;
  for (size_t b = 0; b < bins; ++b) w.weights.push_back(count[b] >= min_entries ? solve(b) : pooled);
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
