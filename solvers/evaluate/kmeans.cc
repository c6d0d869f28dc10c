#include "solvers/evaluate/kmeans.h"

#include <limits>
#include <random>

#include "datasets/errors.h"

namespace switchdyn {
namespace {

// Squared distance of every point to every centre (N x K), by |x|^2 - 2 x.c + |c|^2 (one
// matrix product instead of N K loops), clamped at 0 against rounding.
Eigen::MatrixXd squared_distances(const RowMatrix& points, const RowMatrix& centres) {
  const Eigen::VectorXd point_norms = points.rowwise().squaredNorm();
  const Eigen::RowVectorXd centre_norms = centres.rowwise().squaredNorm().transpose();
  Eigen::MatrixXd d = -2.0 * points * centres.transpose();
  d.colwise() += point_norms;
  d.rowwise() += centre_norms;
  return d.cwiseMax(0.0);
}

// k-means++: each next centre drawn with probability proportional to the squared distance to
// the nearest centre so far (uniformly when every point sits on a centre already).
RowMatrix kmeans_plus_plus_seeds(const RowMatrix& points, int k, std::mt19937_64& rng) {
  const long n = points.rows();
  RowMatrix centres(k, points.cols());
  std::uniform_int_distribution<long> any(0, n - 1);
  centres.row(0) = points.row(any(rng));
  Eigen::VectorXd nearest = (points.rowwise() - centres.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    long pick = any(rng);
    if (nearest.sum() > 0.0) {
      std::discrete_distribution<long> by_distance(nearest.data(), nearest.data() + n);
      pick = by_distance(rng);
    }
    centres.row(c) = points.row(pick);
    nearest = nearest.cwiseMin((points.rowwise() - centres.row(c)).rowwise().squaredNorm());
  }
  return centres;
}

// Nearest centre of each point; returns the inertia.
double assign(const RowMatrix& points, const RowMatrix& centres, std::vector<int>* labels) {
  const Eigen::MatrixXd d = squared_distances(points, centres);
  double inertia = 0.0;
  for (long i = 0; i < points.rows(); ++i) {
    Eigen::Index best;
    inertia += d.row(i).minCoeff(&best);
    (*labels)[i] = static_cast<int>(best);
  }
  return inertia;
}

// Centres as the means of their points; an empty cluster takes the point farthest from its
// own centre, the usual repair, so that k clusters stay k.
void update_centres(const RowMatrix& points, const std::vector<int>& labels, RowMatrix* centres) {
  const int k = static_cast<int>(centres->rows());
  RowMatrix sums = RowMatrix::Zero(k, points.cols());
  Eigen::VectorXd counts = Eigen::VectorXd::Zero(k);
  for (long i = 0; i < points.rows(); ++i) {
    sums.row(labels[i]) += points.row(i);
    counts(labels[i]) += 1.0;
  }
  for (int c = 0; c < k; ++c) {
    if (counts(c) > 0.0) {
      centres->row(c) = sums.row(c) / counts(c);
      continue;
    }
    Eigen::Index farthest;
    squared_distances(points, *centres).rowwise().minCoeff().maxCoeff(&farthest);
    centres->row(c) = points.row(farthest);
  }
}

KMeansResult lloyd(const RowMatrix& points, RowMatrix centres, int iterations) {
  KMeansResult result;
  result.labels.assign(points.rows(), -1);
  std::vector<int> previous;
  for (int it = 0; it < iterations; ++it) {
    previous = result.labels;
    assign(points, centres, &result.labels);
    if (result.labels == previous) break;
    update_centres(points, result.labels, &centres);
  }
  result.inertia = assign(points, centres, &result.labels);
  result.centres = std::move(centres);
  return result;
}

}  // namespace

KMeansResult kmeans(const RowMatrix& points, const KMeansOptions& options) {
  if (options.clusters < 1) throw InputError("k-means: need at least 1 cluster, got " + std::to_string(options.clusters));
  if (points.rows() < 1) throw InputError("k-means: no points");
  std::mt19937_64 rng(options.seed);
  KMeansResult best;
  best.inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < std::max(options.restarts, 1); ++r) {
    KMeansResult run = lloyd(points, kmeans_plus_plus_seeds(points, options.clusters, rng), std::max(options.iterations, 1));
    if (run.inertia < best.inertia) best = std::move(run);
  }
  return best;
}

}  // namespace switchdyn
