#include "ceres_model/frame_reconstruction_cost.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

namespace switchdyn {

FrameProjections::FrameProjections(const RowMatrix& data, int latent_dim) : data_(data), k_(latent_dim) {
  const int frames = static_cast<int>(data.rows());
  factor_of_.assign(frames, 0);
  own_frame_.push_back(-1);
  for (int t = 0; t < frames; ++t) {
    if (data.row(t).array().isNaN().any()) {
      factor_of_[t] = static_cast<int>(own_frame_.size());
      own_frame_.push_back(t);
    }
  }
  factors_ = RowMatrix::Zero(own_frame_.size(), k_ * k_);
  norms_ = RowMatrix::Zero(own_frame_.size(), k_);
  targets_ = RowMatrix::Zero(frames, k_);
  constants_ = Eigen::VectorXd::Zero(frames);
}

namespace {

// U with U^T U = G (G = V L V^T, U = L^{1/2} V^T) and the pseudo-inverse of G, for a
// semi-definite G (channels fewer than K, or most of a frame missing).
void factorize(const Eigen::MatrixXd& g, double* factor, double* norms, Eigen::MatrixXd* pseudo_inverse) {
  const int k = static_cast<int>(g.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(g);
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(0.0);
  const double cut = 1e-12 * std::max(lambda.maxCoeff(), 1e-300);
  Eigen::VectorXd inverse(k);
  for (int i = 0; i < k; ++i) inverse(i) = lambda(i) > cut ? 1.0 / lambda(i) : 0.0;
  const Eigen::MatrixXd u = lambda.cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(factor, k, k) = u;
  for (int i = 0; i < k; ++i) norms[i] = std::sqrt(std::max(g(i, i), 0.0));
  *pseudo_inverse = eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

void FrameProjections::update(const Eigen::MatrixXd& w, const Eigen::VectorXd& b, double sd) {
  const double inv_sd = 1.0 / sd;
  const Eigen::MatrixXd a = w * inv_sd;
  Eigen::MatrixXd pinv_full;
  factorize(a.transpose() * a, factors_.row(0).data(), norms_.row(0).data(), &pinv_full);
  // Fully observed frames, all at once: H = (X - b) A / sd, targets = H G^+.
  const RowMatrix y = (data_.rowwise() - b.transpose()) * inv_sd;
  const RowMatrix h = y * a;  // rows with NaN are redone below
  targets_ = h * pinv_full;
  constants_ = y.rowwise().squaredNorm() - (h.cwiseProduct(targets_)).rowwise().sum();
  Eigen::MatrixXd pinv;
  for (size_t i = 1; i < own_frame_.size(); ++i) {
    const int t = own_frame_[i];
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(k_, k_);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k_);
    double yy = 0.0;
    for (long d = 0; d < data_.cols(); ++d) {
      const double x = data_(t, d);
      if (std::isnan(x)) continue;
      const double yd = (x - b(d)) * inv_sd;
      g.selfadjointView<Eigen::Lower>().rankUpdate(a.row(d).transpose());
      rhs += a.row(d).transpose() * yd;
      yy += yd * yd;
    }
    g = g.selfadjointView<Eigen::Lower>();
    factorize(g, factors_.row(i).data(), norms_.row(i).data(), &pinv);
    const Eigen::VectorXd target = pinv * rhs;
    targets_.row(t) = target.transpose();
    constants_(t) = yy - rhs.dot(target);
  }
  constants_ = constants_.cwiseMax(0.0);  // rounding of a difference of squares
}

FrameReconstructionCost::FrameReconstructionCost(const FrameProjections& projections, int t, int latent_dim,
                                                 const double* noise)
    : projections_(projections), t_(t), k_(latent_dim), noise_(noise) {
  set_num_residuals(noise_ ? k_ + 1 : 2 * k_ + 1);
  mutable_parameter_block_sizes()->assign({k_, k_});
}

bool FrameReconstructionCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int k = k_;
  const double* m = parameters[0];
  const double* ls = parameters[1];
  const double* u = projections_.factor(t_);
  const double* target = projections_.target(t_);
  const int rows = num_residuals();
  double* j_m = jacobians ? jacobians[0] : nullptr;
  double* j_ls = jacobians ? jacobians[1] : nullptr;
  double scale[256], offset[256];  // K <= 256 (ModelConfig)
  for (int c = 0; c < k; ++c) {
    scale[c] = std::exp(ls[c]);
    offset[c] = (noise_ ? m[c] + scale[c] * noise_[c] : m[c]) - target[c];
  }
  // r_i = sum_c U_ic (z_c - z^_c).
  for (int i = 0; i < k; ++i) {
    double sum = 0.0;
    for (int c = 0; c < k; ++c) sum += u[i * k + c] * offset[c];
    residuals[i] = sum;
  }
  if (j_m) std::memset(j_m, 0, sizeof(double) * rows * k);
  if (j_ls) std::memset(j_ls, 0, sizeof(double) * rows * k);
  if (j_m) std::memcpy(j_m, u, sizeof(double) * k * k);
  if (j_ls && noise_) {
    for (int i = 0; i < k; ++i) {
      for (int c = 0; c < k; ++c) j_ls[i * k + c] = u[i * k + c] * scale[c] * noise_[c];
    }
  }
  int row = k;
  if (!noise_) {
    const double* norm = projections_.column_norm(t_);
    for (int c = 0; c < k; ++c, ++row) {
      residuals[row] = scale[c] * norm[c];
      if (j_ls) j_ls[row * k + c] = residuals[row];
    }
  }
  residuals[row] = std::sqrt(*projections_.constant(t_));
  return true;
}

}  // namespace switchdyn
