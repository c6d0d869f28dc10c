#pragma once
// The Jacobian of a few outputs of one state's transition network with respect to its weight
// block, kept in the factored form the network gives it. Every weight of a layer y = W x + b
// enters the outputs only through y, so the layer's columns of the Jacobian are G ⊗ x^T
// (column (p, q) of W is G.col(p) * x_q, column p of b is G.col(p)), G = d outputs / d y. A
// product with the Jacobian then costs what G and W cost, about 2K^2 + K^2 per layer, where the
// dense Jacobian costs 2K times the whole block (2K x 762 at K = 10): the products that the
// conjugate gradients of the transition-weight solves repeat (solvers/train/transition_weight_solver.h).

#include <Eigen/Core>
#include <vector>

namespace switchdyn {

class FactoredWeightJacobian {
 public:
  // A Jacobian of `outputs` rows over a weight block of `weights` values, with no layer yet.
  void reset(int outputs, int weights);
  // A layer y = W x + b: W (rows x input.size(), row-major) at offset `matrix` of the block, or
  // none where matrix < 0; b (rows values) at offset `bias`, or none where bias < 0.
  // by_layer_output = d outputs / d y (outputs x rows).
  template <typename Derived, typename Vector>
  void add_layer(int matrix, int bias, const Eigen::MatrixBase<Derived>& by_layer_output, const Vector& input) {
    Layer& layer = next_layer();
    layer.matrix = matrix;
    layer.bias = bias;
    layer.by_output = by_layer_output;
    layer.input = input;
  }
  // One weight (a PReLU slope) with its own column d outputs / d w.
  template <typename Derived>
  void add_column(int index, const Eigen::MatrixBase<Derived>& column) {
    Column& c = next_column();
    c.index = index;
    c.values = column;
  }
  // Every layer's d outputs / d y left-multiplied by `outer` (the chain rule into a function of
  // the outputs: the residuals of a cost on the transition's mean and log sd).
  void left_multiply(const Eigen::MatrixXd& outer);

  int outputs() const { return outputs_; }
  int weights() const { return weights_; }
  // out (outputs) += J v, v over the weight block.
  void multiply(const double* v, double* out) const;
  // out (weights) += J^T y.
  void multiply_transpose(const double* y, double* out) const;
  // out (weights) += the squared norm of each column of J.
  void add_squared_column_norms(double* out) const;
  // J itself, outputs x weights (for tests).
  Eigen::MatrixXd dense() const;

 private:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  struct Layer {
    int matrix = -1, bias = -1;
    Eigen::MatrixXd by_output;  // outputs x rows of y
    Eigen::VectorXd input;      // x (empty: a layer of a bias alone)
  };
  struct Column {
    int index = 0;
    Eigen::VectorXd values;
  };
  // The storage of the next layer or column: reused from the last reset, so that a Jacobian
  // refilled at every solver iteration allocates nothing after the first.
  Layer& next_layer();
  Column& next_column();

  int outputs_ = 0, weights_ = 0;
  std::vector<Layer> layers_;
  std::vector<Column> columns_;
  int num_layers_ = 0, num_columns_ = 0;
};

}  // namespace switchdyn
