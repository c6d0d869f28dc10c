#include "solvers/evaluate/frame_features.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "solvers/evaluate/gap_filling.h"

namespace switchdyn {
namespace {

// A channel counts as constant when its sd is below this share of its typical magnitude.
constexpr double kRelativeSpreadFloor = 1e-9;

// Mean and sd of one channel over the finite entries of every sequence, in two passes (the
// one-pass sum of squares less the squared mean leaves rounding noise on a constant channel far
// from 0, which would then be blown up to unit variance). NaN mean when nothing is observed.
struct ChannelSpread {
  double mean = 0.0, sd = 0.0;
  bool informative() const { return std::isfinite(mean) && sd > kRelativeSpreadFloor * std::max(1.0, std::abs(mean)); }
};

ChannelSpread channel_spread(const std::vector<RowMatrix>& filled, long c) {
  double sum = 0.0, count = 0.0, squares = 0.0;
  // (A sequence without frames is skipped: a column of an empty matrix offsets a null pointer.)
  for (const RowMatrix& f : filled) {
    if (f.rows() == 0) continue;
    const auto finite = f.col(c).array().isFinite();
    sum += finite.select(f.col(c).array(), 0.0).sum();
    count += finite.cast<double>().sum();
  }
  ChannelSpread spread;
  spread.mean = count > 0.0 ? sum / count : std::nan("");
  for (const RowMatrix& f : filled) {
    if (f.rows() == 0) continue;
    const auto finite = f.col(c).array().isFinite();
    squares += finite.select(f.col(c).array() - spread.mean, 0.0).square().sum();
  }
  spread.sd = count > 0.0 ? std::sqrt(squares / count) : 0.0;
  return spread;
}

}  // namespace

StackedFrames standardized_frames(const std::vector<const RowMatrix*>& sequences) {
  std::vector<RowMatrix> filled;
  StackedFrames out;
  out.begin.push_back(0);
  for (const RowMatrix* s : sequences) {
    filled.push_back(fill_linear(*s));
    out.begin.push_back(out.begin.back() + s->rows());
  }
  const long channels = sequences.empty() ? 0 : sequences.front()->cols();
  std::vector<long> kept;
  std::vector<ChannelSpread> spread;
  for (long c = 0; c < channels; ++c) {
    const ChannelSpread s = channel_spread(filled, c);
    if (!s.informative()) continue;
    kept.push_back(c);
    spread.push_back(s);
  }
  out.values.resize(out.begin.back(), static_cast<long>(kept.size()));
  for (size_t i = 0; i < filled.size(); ++i) {
    if (filled[i].rows() == 0) continue;
    for (size_t k = 0; k < kept.size(); ++k) {
      const long c = kept[k];
      auto column = out.values.col(k).segment(out.begin[i], filled[i].rows());
      column = (filled[i].col(c).array() - spread[k].mean) / spread[k].sd;
      column = column.array().isNaN().select(0.0, column);  // missing from this whole sequence
    }
  }
  return out;
}

RowMatrix principal_component_scores(const RowMatrix& centred, int count) {
  const long f = centred.cols(), keep = std::min<long>(std::max(count, 0), f);
  if (keep == 0 || centred.rows() == 0) return RowMatrix(centred.rows(), keep);
  const Eigen::MatrixXd covariance = centred.transpose() * centred / static_cast<double>(centred.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  // Eigenvalues come in increasing order: the last `keep` columns, reversed, are the leading axes.
  const Eigen::MatrixXd axes = eigen.eigenvectors().rightCols(keep).rowwise().reverse();
  return centred * axes;
}

}  // namespace switchdyn
