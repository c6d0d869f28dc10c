#include "solvers/evaluate/marker_fills.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace switchdyn {
namespace {

using Presence = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// frames x markers: true where every channel of the marker is observed.
Presence marker_presence(const RowMatrix& data, int width) {
  const long markers = data.cols() / width;
  Presence present(data.rows(), markers);
  for (long t = 0; t < data.rows(); ++t) {
    for (long m = 0; m < markers; ++m) present(t, m) = !data.row(t).segment(m * width, width).array().isNaN().any();
  }
  return present;
}

// Spread (sd) of each pair of markers' distance over the frames that hold both: how rigidly they
// move together; infinite for pairs seen together in fewer than three frames.
Eigen::MatrixXd distance_spread(const RowMatrix& data, const Presence& present, int width) {
  const long markers = present.cols(), frames = data.rows();
  Eigen::MatrixXd spread = Eigen::MatrixXd::Constant(markers, markers, std::numeric_limits<double>::infinity());
  constexpr long kMinSharedFrames = 3;
  for (long a = 0; a < markers; ++a) {
    for (long b = a + 1; b < markers; ++b) {
      double sum = 0, sum2 = 0;
      long count = 0;
      for (long t = 0; t < frames; ++t) {
        if (!present(t, a) || !present(t, b)) continue;
        const double dist = (data.row(t).segment(a * width, width) - data.row(t).segment(b * width, width)).norm();
        sum += dist, sum2 += dist * dist, ++count;
      }
      if (count < kMinSharedFrames) continue;
      const double mean = sum / count;
      spread(a, b) = spread(b, a) = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
    }
  }
  return spread;
}

// Principal axes (columns) of the centred rows of x, strongest first, and their variances.
void principal_axes(const Eigen::MatrixXd& x, Eigen::MatrixXd* axes, Eigen::VectorXd* variances) {
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(x, Eigen::ComputeThinV);
  *axes = svd.matrixV();
  *variances = svd.singularValues().array().square();
}

int components_for(const Eigen::VectorXd& variances, double kept) {
  const double total = variances.sum();
  if (!(total > 0)) return 0;
  double sum = 0;
  for (long i = 0; i < variances.size(); ++i) {
    sum += variances(i);
    if (sum >= kept * total) return static_cast<int>(i + 1);
  }
  return static_cast<int>(variances.size());
}

// The gap's marker, then its predictors: the markers observed throughout the gap, less those
// observed least often where the marker is, until enough frames hold all of them.
std::vector<long> pca_training_frames(const Presence& present, const Eigen::MatrixXd& spread, const MarkerGap& gap,
                                      std::vector<long>* predictors, const PcaRegressionOptions& o) {
  const int min_frames = o.min_training_frames;
  const double min_share = o.min_training_share;
  const long markers = present.cols();
  predictors->clear();
  for (long p = 0; p < markers; ++p) {
    if (p != gap.marker && std::isfinite(spread(gap.marker, p)) && present.block(gap.first, p, gap.length(), 1).all()) {
      predictors->push_back(p);
    }
  }
  std::sort(predictors->begin(), predictors->end(),
            [&](long a, long b) { return spread(gap.marker, a) < spread(gap.marker, b); });
  if (static_cast<int>(predictors->size()) > o.max_predictors) predictors->resize(o.max_predictors);
  std::vector<long> with_marker;
  for (long t = 0; t < present.rows(); ++t) {
    if (present(t, gap.marker)) with_marker.push_back(t);
  }
  while (true) {
    std::vector<long> frames;
    for (long t : with_marker) {
      bool all = true;
      for (long p : *predictors) all = all && present(t, p);
      if (all) frames.push_back(t);
    }
    const double needed = std::max<double>(min_frames, min_share * static_cast<double>(with_marker.size()));
    if (static_cast<double>(frames.size()) >= needed || predictors->empty()) return frames;
    // Drop the predictor missing most often where the marker is observed.
    long worst = 0, worst_missing = -1;
    for (size_t i = 0; i < predictors->size(); ++i) {
      long missing = 0;
      for (long t : with_marker) missing += !present(t, (*predictors)[i]);
      if (missing > worst_missing) worst_missing = missing, worst = static_cast<long>(i);
    }
    predictors->erase(predictors->begin() + worst);
  }
}

}  // namespace

std::vector<MarkerGap> marker_gaps(const RowMatrix& data, int width) {
  if (width < 1 || data.cols() % width != 0) throw std::invalid_argument("marker_gaps: channels not a multiple of the marker width");
  const Presence present = marker_presence(data, width);
  std::vector<MarkerGap> gaps;
  for (long m = 0; m < present.cols(); ++m) {
    for (long t = 0; t < present.rows();) {
      if (present(t, m)) { ++t; continue; }
      MarkerGap g;
      g.marker = m;
      g.first = t;
      while (t < present.rows() && !present(t, m)) ++t;
      g.last = t - 1;
      gaps.push_back(g);
    }
  }
  return gaps;
}

RowMatrix fill_pca_regression(const RowMatrix& data, int width, const PcaRegressionOptions& options) {
  RowMatrix out = data;
  const Presence present = marker_presence(data, width);
  const Eigen::MatrixXd spread = distance_spread(data, present, width);
  std::vector<long> predictors;
  for (const MarkerGap& gap : marker_gaps(data, width)) {
    const std::vector<long> frames = pca_training_frames(present, spread, gap, &predictors, options);
    if (predictors.empty() || static_cast<int>(frames.size()) < options.min_training_frames) continue;
    // Columns: the marker's channels first, then each predictor's.
    std::vector<long> channels;
    for (int k = 0; k < width; ++k) channels.push_back(gap.marker * width + k);
    for (long p : predictors) {
      for (int k = 0; k < width; ++k) channels.push_back(p * width + k);
    }
    const long n = static_cast<long>(frames.size()), d = static_cast<long>(channels.size());
    // Each frame relative to its predictors' centroid, axis by axis: the body's travel through
    // the room is not a pattern between markers, and a linear map of world coordinates would
    // have to learn it.
    auto centred_frame = [&](long t) {
      Eigen::RowVectorXd row(d);
      for (long j = 0; j < d; ++j) row(j) = data(t, channels[j]);
      Eigen::RowVectorXd centroid = Eigen::RowVectorXd::Zero(width);
      for (long j = width; j < d; ++j) centroid(j % width) += row(j);
      centroid /= static_cast<double>(predictors.size());
      for (long j = 0; j < d; ++j) row(j) -= centroid(j % width);
      return std::make_pair(row, centroid);
    };
    Eigen::MatrixXd train(n, d);
    for (long i = 0; i < n; ++i) train.row(i) = centred_frame(frames[i]).first;
    const Eigen::RowVectorXd mean = train.colwise().mean();
    Eigen::RowVectorXd scale = ((train.rowwise() - mean).array().square().colwise().sum() / std::max<long>(1, n - 1)).sqrt();
    scale = scale.unaryExpr([](double s) { return s > 1e-12 ? s : 1.0; });
    const Eigen::MatrixXd normalised = (train.rowwise() - mean).array().rowwise() / scale.array();
    Eigen::MatrixXd zeroed = normalised;
    zeroed.leftCols(width).setZero();
    Eigen::MatrixXd axes, axes0;
    Eigen::VectorXd variances, variances0;
    principal_axes(normalised, &axes, &variances);
    principal_axes(zeroed, &axes0, &variances0);
    const int r = std::max(1, components_for(variances0, options.variance_kept));
    const Eigen::MatrixXd v = axes.leftCols(r), v0 = axes0.leftCols(r);
    const Eigen::MatrixXd scores = normalised * v, scores0 = zeroed * v0;
    const Eigen::MatrixXd map = scores0.colPivHouseholderQr().solve(scores);  // r x r: T = T0 B
    Eigen::MatrixXd gap_frames = Eigen::MatrixXd::Zero(gap.length(), d);
    Eigen::MatrixXd centroids(gap.length(), width);
    for (long i = 0; i < gap.length(); ++i) {
      const auto [row, centroid] = centred_frame(gap.first + i);
      centroids.row(i) = centroid;
      gap_frames.row(i).tail(d - width) = (row.tail(d - width) - mean.tail(d - width)).cwiseQuotient(scale.tail(d - width));
    }
    const Eigen::MatrixXd filled = (gap_frames * v0 * map) * v.transpose();
    for (long i = 0; i < gap.length(); ++i) {
      for (int k = 0; k < width; ++k) {
        double& entry = out(gap.first + i, channels[k]);
        if (std::isnan(entry)) entry = filled(i, k) * scale(k) + mean(k) + centroids(i, k);
      }
    }
  }
  return out;
}

namespace {

// The rigid motion that best takes the points `from` to `to` (Kabsch): x -> rotation (x - from_centre) + to_centre.
// With fewer than three points, the centroid's translation alone.
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d from_centre, to_centre;
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * (x - from_centre) + to_centre; }
};

RigidMotion rigid_motion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to, const Eigen::VectorXd& weight) {
  RigidMotion m;
  const Eigen::VectorXd w = weight / weight.sum();
  m.from_centre = from * w;
  m.to_centre = to * w;
  if (from.cols() < 3) return m;
  const Eigen::Matrix3d cov = (to.colwise() - m.to_centre) * w.asDiagonal() * (from.colwise() - m.from_centre).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  fix(2, 2) = rotation.determinant() < 0 ? -1.0 : 1.0;  // no reflection
  m.rotation = svd.matrixU() * fix * svd.matrixV().transpose();
  return m;
}

}  // namespace

RowMatrix fill_rigid_body(const RowMatrix& data, const RigidBodyOptions& options) {
  constexpr int kWidth = 3;
  if (data.cols() % kWidth != 0) throw std::invalid_argument("fill_rigid_body: channels are not x/y/z triplets");
  if (options.donors < 1 || !(options.rigidity_power >= 0) || !std::isfinite(options.rigidity_power)) {
    throw std::invalid_argument("fill_rigid_body: needs at least one donor and a finite rigidity power >= 0");
  }
  RowMatrix out = data;
  const Presence present = marker_presence(data, kWidth);
  const long markers = present.cols(), frames = data.rows();
  auto position = [&](long t, long m) -> Eigen::Vector3d { return data.row(t).segment<kWidth>(m * kWidth).transpose(); };
  const Eigen::MatrixXd spread = distance_spread(data, present, kWidth);
  for (const MarkerGap& gap : marker_gaps(data, kWidth)) {
    const long left = gap.first - 1, right = gap.last + 1;
    const bool has_left = left >= 0, has_right = right < frames;
    if (!has_left && !has_right) continue;
    std::vector<long> donors;
    for (long p = 0; p < markers; ++p) {
      if (p == gap.marker || !std::isfinite(spread(gap.marker, p))) continue;
      const long from = has_left ? left : gap.first, to = has_right ? right : gap.last;
      if (present.block(from, p, to - from + 1, 1).all()) donors.push_back(p);
    }
    if (donors.empty()) continue;
    std::sort(donors.begin(), donors.end(), [&](long a, long b) { return spread(gap.marker, a) < spread(gap.marker, b); });
    if (static_cast<int>(donors.size()) > options.donors) donors.resize(options.donors);
    const long k = static_cast<long>(donors.size());
    Eigen::VectorXd weight(k);
    // Spreads floored so that a donor moving exactly with the marker (a noiseless recording)
    // does not divide by zero.
    constexpr double kSpreadFloor = 1e-9;
    const double tightest = std::max(spread(gap.marker, donors[0]), kSpreadFloor);
    for (long i = 0; i < k; ++i) {
      weight(i) = std::pow(tightest / std::max(spread(gap.marker, donors[i]), kSpreadFloor), options.rigidity_power);
    }
    auto donor_positions = [&](long t) {
      Eigen::Matrix3Xd p(3, k);
      for (long i = 0; i < k; ++i) p.col(i) = position(t, donors[i]);
      return p;
    };
    auto write = [&](long t, const Eigen::Vector3d& fill) {
      for (int c = 0; c < kWidth; ++c) {
        double& entry = out(t, gap.marker * kWidth + c);
        if (std::isnan(entry)) entry = fill(c);
      }
    };
    // The marker at an edge frame, moved as the donors moved from there to t; the two edges'
    // carries blended linearly.
    auto carry = [&](long edge, long t) -> Eigen::Vector3d {
      return rigid_motion(donor_positions(edge), donor_positions(t), weight).apply(position(edge, gap.marker));
    };
    for (long t = gap.first; t <= gap.last; ++t) {
      if (has_left && has_right) {
        const double u = static_cast<double>(t - left) / static_cast<double>(right - left);
        write(t, (1 - u) * carry(left, t) + u * carry(right, t));
      } else {
        write(t, carry(has_left ? left : right, t));
      }
    }
  }
  return out;
}

namespace {

// The median distance of each pair of markers over the frames that hold both (0 where fewer
// than three frames do: their spread is infinite and they are never neighbours).
Eigen::MatrixXd median_distance(const RowMatrix& data, const Presence& present) {
  const long markers = present.cols();
  Eigen::MatrixXd median = Eigen::MatrixXd::Zero(markers, markers);
  std::vector<double> distances;
  for (long a = 0; a < markers; ++a) {
    for (long b = a + 1; b < markers; ++b) {
      distances.clear();
      for (long t = 0; t < data.rows(); ++t) {
        if (present(t, a) && present(t, b)) distances.push_back((data.row(t).segment<3>(3 * a) - data.row(t).segment<3>(3 * b)).norm());
      }
      if (distances.size() < 3) continue;
      std::nth_element(distances.begin(), distances.begin() + static_cast<long>(distances.size() / 2), distances.end());
      median(a, b) = median(b, a) = distances[distances.size() / 2];
    }
  }
  return median;
}

}  // namespace

ConstrainedFill constrain_marker_distances(const RowMatrix& gappy, const RowMatrix& filled, const RowMatrix& sd,
                                           const DistanceConstraintOptions& options) {
  constexpr int kWidth = 3;
  if (gappy.cols() % kWidth != 0) throw std::invalid_argument("constrain_marker_distances: channels are not x/y/z triplets");
  if (filled.rows() != gappy.rows() || filled.cols() != gappy.cols() || sd.rows() != gappy.rows() || sd.cols() != gappy.cols()) {
    throw std::invalid_argument("constrain_marker_distances: the gappy data, the fill and its sd must have the same shape");
  }
  if (options.neighbours < 1 || options.iterations < 1) {
    throw std::invalid_argument("constrain_marker_distances: needs at least one neighbour and one iteration");
  }
  ConstrainedFill out{filled, sd};
  const Presence present = marker_presence(gappy, kWidth);
  const long markers = present.cols();
  const Eigen::MatrixXd spread = distance_spread(gappy, present, kWidth), median = median_distance(gappy, present);
  constexpr double kSpreadFloor = 1e-9;  // a neighbour moving exactly with the marker
  std::vector<long> neighbours;
  for (long t = 0; t < gappy.rows(); ++t) {
    for (long m = 0; m < markers; ++m) {
      if (!gappy.row(t).segment<kWidth>(m * kWidth).array().isNaN().all()) continue;
      const Eigen::Vector3d start = filled.row(t).segment<kWidth>(m * kWidth).transpose();
      const double variance = sd.row(t).segment<kWidth>(m * kWidth).array().square().mean();
      if (!start.allFinite() || !(variance > 0) || !std::isfinite(variance)) continue;
      neighbours.clear();
      for (long j = 0; j < markers; ++j) {
        if (j != m && present(t, j) && std::isfinite(spread(m, j))) neighbours.push_back(j);
      }
      if (neighbours.empty()) continue;
      std::sort(neighbours.begin(), neighbours.end(), [&](long a, long b) { return spread(m, a) < spread(m, b); });
      if (static_cast<int>(neighbours.size()) > options.neighbours) neighbours.resize(options.neighbours);
      const double share = 1.0 / static_cast<double>(neighbours.size());
      std::vector<Eigen::Vector3d> at;
      std::vector<double> precision, target;
      for (long j : neighbours) {
        at.push_back(gappy.row(t).segment<kWidth>(j * kWidth).transpose());
        precision.push_back(share / std::max(spread(m, j) * spread(m, j), kSpreadFloor * kSpreadFloor));
        target.push_back(median(m, j));
      }
      auto cost = [&](const Eigen::Vector3d& x) {
        double sum = (x - start).squaredNorm() / variance;
        for (size_t j = 0; j < at.size(); ++j) sum += precision[j] * std::pow((x - at[j]).norm() - target[j], 2);
        return sum;
      };
      Eigen::Vector3d p = start;
      Eigen::Matrix3d hessian = Eigen::Matrix3d::Identity() / variance;
      for (int iteration = 0; iteration < options.iterations; ++iteration) {
        hessian = Eigen::Matrix3d::Identity() / variance;
        Eigen::Vector3d gradient = (p - start) / variance;
        for (size_t j = 0; j < at.size(); ++j) {
          const Eigen::Vector3d offset = p - at[j];
          const double distance = offset.norm();
          if (distance < kSpreadFloor) continue;
          const Eigen::Vector3d direction = offset / distance;
          hessian += precision[j] * direction * direction.transpose();
          gradient += precision[j] * (distance - target[j]) * direction;
        }
        // The Gauss-Newton step, halved until it lowers the cost: near a neighbour, or with
        // neighbours nearly in line, the full step can overshoot.
        const Eigen::Vector3d step = hessian.ldlt().solve(gradient);
        const double now = cost(p);
        double scale = 1.0;
        constexpr int kMaxHalvings = 20;
        for (int h = 0; h < kMaxHalvings && !(cost(p - scale * step) <= now); ++h) scale *= 0.5;
        if (!(cost(p - scale * step) <= now)) break;
        p -= scale * step;
      }
      const Eigen::Vector3d posterior_variance = hessian.inverse().diagonal();
      for (int c = 0; c < kWidth; ++c) {
        out.mean(t, m * kWidth + c) = p(c);
        out.sd(t, m * kWidth + c) = std::sqrt(posterior_variance(c));
      }
    }
  }
  return out;
}

}  // namespace switchdyn
