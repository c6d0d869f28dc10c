#include "ceres_model/factored_weight_jacobian.h"

namespace switchdyn {

void FactoredWeightJacobian::reset(int outputs, int weights) {
  outputs_ = outputs;
  weights_ = weights;
  num_layers_ = num_columns_ = 0;
}

FactoredWeightJacobian::Layer& FactoredWeightJacobian::next_layer() {
  if (num_layers_ == static_cast<int>(layers_.size())) layers_.emplace_back();
  return layers_[num_layers_++];
}

FactoredWeightJacobian::Column& FactoredWeightJacobian::next_column() {
  if (num_columns_ == static_cast<int>(columns_.size())) columns_.emplace_back();
  return columns_[num_columns_++];
}

void FactoredWeightJacobian::left_multiply(const Eigen::MatrixXd& outer) {
  for (int l = 0; l < num_layers_; ++l) layers_[l].by_output = outer * layers_[l].by_output;
  for (int c = 0; c < num_columns_; ++c) columns_[c].values = outer * columns_[c].values;
  outputs_ = static_cast<int>(outer.rows());
}

// J v = sum over layers of G (V x + v_b), plus the single columns times their entries.
void FactoredWeightJacobian::multiply(const double* v, double* out) const {
  Eigen::Map<Eigen::VectorXd> result(out, outputs_);
  Eigen::VectorXd layer_change;
  for (int l = 0; l < num_layers_; ++l) {
    const Layer& layer = layers_[l];
    const int rows = static_cast<int>(layer.by_output.cols());
    layer_change.setZero(rows);
    if (layer.matrix >= 0) {
      layer_change.noalias() += Eigen::Map<const RowMatrix>(v + layer.matrix, rows, layer.input.size()) * layer.input;
    }
    if (layer.bias >= 0) layer_change += Eigen::Map<const Eigen::VectorXd>(v + layer.bias, rows);
    result.noalias() += layer.by_output * layer_change;
  }
  for (int c = 0; c < num_columns_; ++c) result += columns_[c].values * v[columns_[c].index];
}

// J^T y: per layer h = G^T y, then h x^T into W's entries and h into b's.
void FactoredWeightJacobian::multiply_transpose(const double* y, double* out) const {
  const Eigen::Map<const Eigen::VectorXd> residual(y, outputs_);
  Eigen::VectorXd h;
  for (int l = 0; l < num_layers_; ++l) {
    const Layer& layer = layers_[l];
    const int rows = static_cast<int>(layer.by_output.cols());
    h.noalias() = layer.by_output.transpose() * residual;
    if (layer.matrix >= 0) {
      Eigen::Map<RowMatrix>(out + layer.matrix, rows, layer.input.size()).noalias() += h * layer.input.transpose();
    }
    if (layer.bias >= 0) Eigen::Map<Eigen::VectorXd>(out + layer.bias, rows) += h;
  }
  for (int c = 0; c < num_columns_; ++c) out[columns_[c].index] += columns_[c].values.dot(residual);
}

// Column (p, q) of W is G.col(p) x_q: its squared norm is |G.col(p)|^2 x_q^2.
void FactoredWeightJacobian::add_squared_column_norms(double* out) const {
  for (int l = 0; l < num_layers_; ++l) {
    const Layer& layer = layers_[l];
    const int rows = static_cast<int>(layer.by_output.cols());
    const Eigen::VectorXd norms = layer.by_output.colwise().squaredNorm().transpose();
    if (layer.matrix >= 0) {
      Eigen::Map<RowMatrix>(out + layer.matrix, rows, layer.input.size()).noalias() +=
          norms * layer.input.array().square().matrix().transpose();
    }
    if (layer.bias >= 0) Eigen::Map<Eigen::VectorXd>(out + layer.bias, rows) += norms;
  }
  for (int c = 0; c < num_columns_; ++c) out[columns_[c].index] += columns_[c].values.squaredNorm();
}

Eigen::MatrixXd FactoredWeightJacobian::dense() const {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(outputs_, weights_);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(weights_);
  for (int w = 0; w < weights_; ++w) {
    unit(w) = 1.0;
    multiply(unit.data(), j.col(w).data());
    unit(w) = 0.0;
  }
  return j;
}

}  // namespace switchdyn
