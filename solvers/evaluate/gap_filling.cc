#include "solvers/evaluate/gap_filling.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "datasets/errors.h"

namespace switchdyn {
namespace {

// Observed (frame, value) pairs of one channel.
void observed_samples(const RowMatrix& data, long c, std::vector<double>* t, std::vector<double>* y) {
  for (long r = 0; r < data.rows(); ++r) {
    if (std::isnan(data(r, c))) continue;
    t->push_back(static_cast<double>(r));
    y->push_back(data(r, c));
  }
}

// Second derivatives of the natural cubic spline through (t, y), by the tridiagonal system.
std::vector<double> spline_second_derivatives(const std::vector<double>& t, const std::vector<double>& y) {
  const size_t n = t.size();
  std::vector<double> m(n, 0.0);
  if (n < 3) return m;
  std::vector<double> diag(n, 0.0), upper(n, 0.0), rhs(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    diag[i] = 2.0 * (h0 + h1);
    upper[i] = h1;
    rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
  }
  // Thomas algorithm over the interior unknowns 1..n-2 (m_0 = m_{n-1} = 0).
  for (size_t i = 2; i + 1 < n; ++i) {
    const double lower = t[i] - t[i - 1];
    const double factor = lower / diag[i - 1];
    diag[i] -= factor * upper[i - 1];
    rhs[i] -= factor * rhs[i - 1];
  }
  for (size_t i = n - 2; i >= 1; --i) {
    m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
    if (i == 1) break;
  }
  return m;
}

template <typename Interpolate>
RowMatrix fill_each_channel(const RowMatrix& data, Interpolate interpolate) {
  RowMatrix out = data;
  for (long c = 0; c < data.cols(); ++c) {
    std::vector<double> t, y;
    observed_samples(data, c, &t, &y);
    if (t.empty()) continue;
    const std::vector<double> extra = interpolate.prepare(t, y);
    size_t segment = 0;
    for (long r = 0; r < data.rows(); ++r) {
      if (!std::isnan(data(r, c))) continue;
      const double x = static_cast<double>(r);
      if (x < t.front()) {
        out(r, c) = y.front();
      } else if (x > t.back()) {
        out(r, c) = y.back();
      } else {
        while (t[segment + 1] < x) ++segment;
        out(r, c) = interpolate.at(t, y, extra, segment, x);
      }
    }
  }
  return out;
}

struct Linear {
  std::vector<double> prepare(const std::vector<double>&, const std::vector<double>&) const { return {}; }
  double at(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>&, size_t i, double x) const {
    const double u = (x - t[i]) / (t[i + 1] - t[i]);
    return (1 - u) * y[i] + u * y[i + 1];
  }
};

struct NaturalSpline {
  std::vector<double> prepare(const std::vector<double>& t, const std::vector<double>& y) const {
    return spline_second_derivatives(t, y);
  }
  double at(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& m, size_t i, double x) const {
    const double h = t[i + 1] - t[i];
    const double a = (t[i + 1] - x) / h, b = (x - t[i]) / h;
    return a * y[i] + b * y[i + 1] + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
  }
};

}  // namespace

namespace {

// reconstruction + the interpolated residual in the gaps, the data elsewhere.
template <typename Interpolate>
RowMatrix fill_with_residual(const RowMatrix& data, const RowMatrix& reconstruction, Interpolate interpolate) {
  const RowMatrix residual = data - reconstruction;  // NaN where the data is missing
  // A channel never observed keeps the reconstruction alone.
  const RowMatrix filled = interpolate(residual).unaryExpr([](double v) { return std::isnan(v) ? 0.0 : v; });
  return (data.array().isNaN()).select(reconstruction + filled, data);
}

}  // namespace

RowMatrix fill_with_residual_interpolation(const RowMatrix& data, const RowMatrix& reconstruction) {
  return fill_with_residual(data, reconstruction, fill_linear);
}

RowMatrix fill_with_residual_spline(const RowMatrix& data, const RowMatrix& reconstruction) {
  return fill_with_residual(data, reconstruction, fill_cubic_spline);
}

RowMatrix residual_interpolation_sd(const RowMatrix& data, const RowMatrix& reconstruction_sd,
                                    const Eigen::VectorXd& carry_sd) {
  RowMatrix sd = RowMatrix::Zero(data.rows(), data.cols());
  const long frames = data.rows();
  for (long c = 0; c < data.cols(); ++c) {
    std::vector<long> observed;
    for (long t = 0; t < frames; ++t) {
      if (!std::isnan(data(t, c))) observed.push_back(t);
    }
    const double step_var = carry_sd(c) * carry_sd(c);
    size_t next = 0;  // first observed frame after t
    for (long t = 0; t < frames; ++t) {
      while (next < observed.size() && observed[next] <= t) ++next;
      if (!std::isnan(data(t, c))) continue;
      double bridge = 0.0;
      const bool before = next > 0, after = next < observed.size();
      if (before && after) {
        const double a = static_cast<double>(t - observed[next - 1]), b = static_cast<double>(observed[next] - t);
        bridge = step_var * a * b / (a + b);
      } else if (before || after) {
        bridge = step_var * static_cast<double>(before ? t - observed[next - 1] : observed[next] - t);
      }
      sd(t, c) = std::sqrt(reconstruction_sd(t, c) * reconstruction_sd(t, c) + bridge);
    }
  }
  return sd;
}

std::string to_string(Imputer imputer) {
  switch (imputer) {
    case Imputer::kCombined: return "combined";
    case Imputer::kResidualSpline: return "residual-spline";
    case Imputer::kResidualInterpolation: return "residual-interpolation";
    case Imputer::kPosteriorMean: return "posterior-mean";
  }
  return "?";
}

Imputer parse_imputer(const std::string& text) {
  for (Imputer i : kImputers) {
    if (text == to_string(i)) return i;
  }
  throw InputError("--imputer: expected combined, residual-spline, residual-interpolation or posterior-mean, got '" + text +
                   "'");
}

RowMatrix impute_missing(const RowMatrix& data, const RowMatrix& reconstruction, Imputer imputer) {
  switch (imputer) {
    case Imputer::kResidualSpline: return fill_with_residual_spline(data, reconstruction);
    case Imputer::kResidualInterpolation: return fill_with_residual_interpolation(data, reconstruction);
    case Imputer::kPosteriorMean: break;
    case Imputer::kCombined: throw std::invalid_argument("impute_missing: the combined imputer needs the model (impute_combined)");
  }
  return (data.array().isNaN()).select(reconstruction, data);
}

RowMatrix fill_hold_last(const RowMatrix& data) {
  RowMatrix out = fill_linear(data);  // leading gaps: the first observed value
  for (long c = 0; c < data.cols(); ++c) {
    double last = std::nan("");
    for (long r = 0; r < data.rows(); ++r) {
      if (!std::isnan(data(r, c))) last = data(r, c);
      else if (!std::isnan(last)) out(r, c) = last;
    }
  }
  return out;
}

RowMatrix fill_linear(const RowMatrix& data) { return fill_each_channel(data, Linear{}); }
RowMatrix fill_cubic_spline(const RowMatrix& data) { return fill_each_channel(data, NaturalSpline{}); }

}  // namespace switchdyn
