#include "ceres_model/transition_derivatives.h"

#include <cmath>

namespace switchdyn {
namespace {

constexpr int kMaxLagsOnStack = 16;

using RowMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

RowMap square_at(const double* w, int offset, int k) { return RowMap(w + offset, k, k); }
Eigen::Map<const Eigen::VectorXd> vector_at(const double* w, int offset, int k) {
  return Eigen::Map<const Eigen::VectorXd>(w + offset, k);
}

// Soft clamp of the log sd and its derivative.
template <typename Vector>
void clamp_log_sd(const Vector& raw, Vector* log_sd, Vector* slope) {
  const Vector t = (raw.array() / kLogSdLimit).tanh();
  *log_sd = kLogSdLimit * t;
  *slope = 1.0 - t.array().square();
}

void linear_transition(const TransitionLayout& layout, const double* w, const double* const* z, bool want_inputs,
                       bool want_weights, TransitionDerivatives* out, FactoredWeightJacobian* factored) {
  const int k = layout.latent_dim();
  out->mean = vector_at(w, layout.linear_bias(), k);
  for (int j = 0; j < layout.num_lags(); ++j) out->mean += square_at(w, layout.linear(j), k) * vector_at(z[j], 0, k);
  Eigen::VectorXd clamp_slope, raw = vector_at(w, layout.log_sd_head(), k);
  clamp_log_sd(raw, &out->log_sd, &clamp_slope);
  if (want_inputs) {
    for (int j = 0; j < layout.num_lags(); ++j) {
      out->mean_by_input[j] = square_at(w, layout.linear(j), k);
      out->log_sd_by_input[j].setZero();
    }
  }
  if (factored) {
    // mean = c + sum_j L_j z_j, log sd = clamp(gamma).
    factored->reset(2 * k, layout.size());
    Eigen::MatrixXd by_mean = Eigen::MatrixXd::Zero(2 * k, k), by_log_sd = Eigen::MatrixXd::Zero(2 * k, k);
    by_mean.topRows(k).setIdentity();
    by_log_sd.bottomRows(k).diagonal() = clamp_slope;
    for (int j = 0; j < layout.num_lags(); ++j) factored->add_layer(layout.linear(j), -1, by_mean, vector_at(z[j], 0, k));
    factored->add_layer(-1, layout.linear_bias(), by_mean, Eigen::VectorXd());
    factored->add_layer(-1, layout.log_sd_head(), by_log_sd, Eigen::VectorXd());
  }
  if (!want_weights) return;
  for (int p = 0; p < k; ++p) {
    for (int j = 0; j < layout.num_lags(); ++j) {
      for (int q = 0; q < k; ++q) out->mean_by_weights(p, layout.linear(j) + p * k + q) = z[j][q];
    }
    out->mean_by_weights(p, layout.linear_bias() + p) = 1.0;
    out->log_sd_by_weights(p, layout.log_sd_head() + p) = clamp_slope(p);
  }
}

// The network's layers into *factored, the outputs [mean; log sd]: a layer y feeding the mean
// has d [mean; log sd] / d y = [U; (d log sd / d mean) U] with U = d mean / d y; the log sd
// head's layer reaches the log sd alone.
template <typename Vector, typename Square, typename Matrix>
void add_network_layers(const TransitionLayout& layout, const double* w, const Matrix& z, const Matrix& unit_slope,
                        const Vector& hidden, const Vector& hidden_by_alpha, const Square& mean_by_hidden,
                        const Square& log_sd_by_mean, const Vector* gate, const Vector& mix_slope, const Vector& mean,
                        const Vector& head_slope, const Vector& clamp_slope, FactoredWeightJacobian* factored) {
  const int k = layout.latent_dim(), lags = layout.num_lags();
  factored->reset(2 * k, layout.size());
  Eigen::MatrixXd by_layer(2 * k, k);
  auto through_mean = [&](const Eigen::MatrixXd& mean_by_layer) {
    by_layer.topRows(k) = mean_by_layer;
    by_layer.bottomRows(k).noalias() = log_sd_by_mean * mean_by_layer;
    return by_layer;
  };
  for (int j = 0; j < lags; ++j) {
    // Table 1's FC_{s,l}: pre_j = A_j z_j + a_j, through the PReLU into hidden.
    const Eigen::MatrixXd u = mean_by_hidden * unit_slope.col(j).asDiagonal();
    factored->add_layer(layout.lag_hidden(j), layout.lag_hidden(j) + k * k, through_mean(u), z.col(j));
  }
  const Eigen::VectorXd hidden_by_slope = mean_by_hidden * hidden_by_alpha;
  by_layer.col(0).head(k) = hidden_by_slope;
  by_layer.col(0).tail(k).noalias() = log_sd_by_mean * hidden_by_slope;
  factored->add_column(layout.hidden_slope(), by_layer.col(0));
  // FC_s: mlp = B hidden + beta (weighted by the gate where there is one).
  const Eigen::VectorXd mean_by_mlp = gate ? Eigen::VectorXd(*gate) : Eigen::VectorXd::Ones(k);
  factored->add_layer(layout.output(), layout.output() + k * k, through_mean(mean_by_mlp.asDiagonal()), hidden);
  if (gate) {
    const Eigen::VectorXd linear_weight = (1.0 - gate->array()).matrix();
    for (int j = 0; j < lags; ++j) factored->add_layer(layout.linear(j), -1, through_mean(linear_weight.asDiagonal()), z.col(j));
    factored->add_layer(-1, layout.linear_bias(), through_mean(linear_weight.asDiagonal()), Eigen::VectorXd());
    factored->add_layer(layout.gate(), layout.gate() + k * k, through_mean(Eigen::VectorXd(mix_slope).asDiagonal()), hidden);
  }
  // FC'_s: raw log sd = C PReLU(mean) + gamma, then the soft clamp.
  by_layer.setZero();
  by_layer.bottomRows(k).diagonal() = clamp_slope;
  factored->add_layer(layout.log_sd_head(), layout.log_sd_head() + k * k, by_layer, mean.cwiseProduct(head_slope));
  Eigen::VectorXd head_by_slope = Eigen::VectorXd::Zero(2 * k);
  head_by_slope.tail(k) = clamp_slope.cwiseProduct(square_at(w, layout.log_sd_head(), k) * mean.cwiseMin(0.0));
  factored->add_column(layout.head_slope(), head_by_slope);
}

// MaxK bounds K and the number of lags at compile time so that every temporary lives on the
// stack (this runs once per frame, state and solver iteration); Eigen::Dynamic lifts the bound.
// K fixes the latent dimension at compile time (Eigen::Dynamic: any K up to MaxK), for the
// small K where Eigen's fixed-size products beat its dynamic-size loops.
template <int K, int MaxK>
void network_transition(const TransitionLayout& layout, const double* w, const double* const* lagged, bool want_inputs,
                        bool want_weights, TransitionDerivatives* out, FactoredWeightJacobian* factored) {
  using Vector = Eigen::Matrix<double, K, 1, 0, MaxK, 1>;
  using Square = Eigen::Matrix<double, K, K, 0, MaxK, MaxK>;
  using Matrix = Eigen::Matrix<double, K, Eigen::Dynamic, 0, MaxK, MaxK == Eigen::Dynamic ? Eigen::Dynamic : kMaxLagsOnStack>;
  const int k = layout.latent_dim(), lags = layout.num_lags();
  const bool gated = layout.type() == TransitionType::kGated;
  const double alpha = w[layout.hidden_slope()], alpha_head = w[layout.head_slope()];

  // Forward pass, keeping what the backward pass needs (column j belongs to lag j).
  Matrix z(k, lags), pre(k, lags), unit_slope(k, lags);
  Vector hidden = Vector::Zero(k), hidden_by_alpha = Vector::Zero(k);
  for (int j = 0; j < lags; ++j) {
    z.col(j) = vector_at(lagged[j], 0, k);
    pre.col(j) = square_at(w, layout.lag_hidden(j), k) * z.col(j) + vector_at(w, layout.lag_hidden(j) + k * k, k);
    unit_slope.col(j) = pre.col(j).unaryExpr([alpha](double v) { return v > 0 ? 1.0 : alpha; });
    hidden += pre.col(j).cwiseProduct(unit_slope.col(j));
    hidden_by_alpha += pre.col(j).cwiseMin(0.0);
  }
  const Vector mlp = square_at(w, layout.output(), k) * hidden + vector_at(w, layout.output() + k * k, k);
  Square mean_by_hidden = square_at(w, layout.output(), k);  // d mean / d hidden
  Vector mean_by_mlp = Vector::Ones(k);                      // d mean_p / d mlp_p
  Vector linear, gate, mix_slope;
  if (gated) {
    linear = vector_at(w, layout.linear_bias(), k);
    for (int j = 0; j < lags; ++j) linear += square_at(w, layout.linear(j), k) * z.col(j);
    gate = (-(square_at(w, layout.gate(), k) * hidden + vector_at(w, layout.gate() + k * k, k))).array().exp();
    gate = (1.0 / (1.0 + gate.array())).matrix();
    out->mean = ((1.0 - gate.array()) * linear.array() + gate.array() * mlp.array()).matrix();
    mix_slope = ((mlp - linear).array() * gate.array() * (1.0 - gate.array())).matrix();  // d mean / d gate logit
    mean_by_hidden = gate.asDiagonal() * mean_by_hidden + mix_slope.asDiagonal() * Square(square_at(w, layout.gate(), k));
    mean_by_mlp = gate;
  } else {
    out->mean = mlp;
  }
  const Vector mean = out->mean;
  const Vector head_slope = mean.unaryExpr([alpha_head](double v) { return v > 0 ? 1.0 : alpha_head; });
  const Vector head_input = mean.cwiseProduct(head_slope);
  Vector clamp_slope, log_sd;
  const Vector raw = square_at(w, layout.log_sd_head(), k) * head_input + vector_at(w, layout.log_sd_head() + k * k, k);
  clamp_log_sd(raw, &log_sd, &clamp_slope);
  out->log_sd = log_sd;
  // d log sd / d mean.
  const Square log_sd_by_mean = clamp_slope.asDiagonal() * Square(square_at(w, layout.log_sd_head(), k)) * head_slope.asDiagonal();

  if (want_inputs) {
    for (int j = 0; j < lags; ++j) {
      Square d = mean_by_hidden * unit_slope.col(j).asDiagonal() * Square(square_at(w, layout.lag_hidden(j), k));
      if (gated) d += (1.0 - gate.array()).matrix().asDiagonal() * Square(square_at(w, layout.linear(j), k));
      out->mean_by_input[j] = d;
      out->log_sd_by_input[j] = log_sd_by_mean * d;
    }
  }
  if (factored) {
    add_network_layers(layout, w, z, unit_slope, hidden, hidden_by_alpha, mean_by_hidden, log_sd_by_mean, gated ? &gate : nullptr,
                       mix_slope, mean, head_slope, clamp_slope, factored);
  }
  if (!want_weights) return;
  Eigen::MatrixXd& dm = out->mean_by_weights;
  for (int j = 0; j < lags; ++j) {
    for (int p = 0; p < k; ++p) {
      const Vector column = mean_by_hidden.col(p) * unit_slope(p, j);
      for (int q = 0; q < k; ++q) dm.col(layout.lag_hidden(j) + p * k + q) = column * z(q, j);
      dm.col(layout.lag_hidden(j) + k * k + p) = column;
    }
  }
  dm.col(layout.hidden_slope()) = mean_by_hidden * hidden_by_alpha;
  for (int p = 0; p < k; ++p) {
    for (int q = 0; q < k; ++q) dm(p, layout.output() + p * k + q) = mean_by_mlp(p) * hidden(q);
    dm(p, layout.output() + k * k + p) = mean_by_mlp(p);
    if (!gated) continue;
    for (int j = 0; j < lags; ++j) {
      for (int q = 0; q < k; ++q) dm(p, layout.linear(j) + p * k + q) = (1.0 - gate(p)) * z(q, j);
    }
    dm(p, layout.linear_bias() + p) = 1.0 - gate(p);
    for (int q = 0; q < k; ++q) dm(p, layout.gate() + p * k + q) = mix_slope(p) * hidden(q);
    dm(p, layout.gate() + k * k + p) = mix_slope(p);
  }
  Eigen::MatrixXd& ds = out->log_sd_by_weights;
  ds.noalias() = log_sd_by_mean * dm;
  const Vector head_by_alpha = mean.cwiseMin(0.0);
  for (int p = 0; p < k; ++p) {
    for (int q = 0; q < k; ++q) ds(p, layout.log_sd_head() + p * k + q) += clamp_slope(p) * head_input(q);
    ds(p, layout.log_sd_head() + k * k + p) += clamp_slope(p);
  }
  ds.col(layout.head_slope()) += clamp_slope.cwiseProduct(square_at(w, layout.log_sd_head(), k) * head_by_alpha);
}

}  // namespace

void transition_with_derivatives(const TransitionLayout& layout, const double* weights, const double* const* lagged,
                                 bool want_inputs, bool want_weights, TransitionDerivatives* out,
                                 FactoredWeightJacobian* factored) {
  const int k = layout.latent_dim(), lags = layout.num_lags();
  // Sizes change only when *out is reused for another shape, so a reused out allocates nothing.
  if (want_inputs) {
    out->mean_by_input.resize(lags);
    out->log_sd_by_input.resize(lags);
    for (int j = 0; j < lags; ++j) {
      out->mean_by_input[j].setZero(k, k);
      out->log_sd_by_input[j].setZero(k, k);
    }
  }
  if (want_weights) {
    out->mean_by_weights.setZero(k, layout.size());
    out->log_sd_by_weights.setZero(k, layout.size());
  }
  constexpr int kStackBound = 16;
  if (layout.type() == TransitionType::kLinear) {
    linear_transition(layout, weights, lagged, want_inputs, want_weights, out, factored);
  } else if (lags > kMaxLagsOnStack || k > kStackBound) {
    network_transition<Eigen::Dynamic, Eigen::Dynamic>(layout, weights, lagged, want_inputs, want_weights, out, factored);
  } else if (k == 2) {
    network_transition<2, 2>(layout, weights, lagged, want_inputs, want_weights, out, factored);
  } else if (k == 5) {
    network_transition<5, 5>(layout, weights, lagged, want_inputs, want_weights, out, factored);
  } else {
    network_transition<Eigen::Dynamic, kStackBound>(layout, weights, lagged, want_inputs, want_weights, out, factored);
  }
}

}  // namespace switchdyn
