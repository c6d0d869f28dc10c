#include "solvers/model/normalization.h"

#include <algorithm>
#include <cmath>

#include "datasets/errors.h"

namespace switchdyn {

std::string to_string(NormalizationMode mode) {
  switch (mode) {
    case NormalizationMode::kChannelMeanGlobalScale: return "channel-mean";
    case NormalizationMode::kGlobal: return "global";
    case NormalizationMode::kChannel: return "channel";
    case NormalizationMode::kNone: return "none";
  }
  return "?";
}

NormalizationMode parse_normalization_mode(const std::string& text) {
  if (text == "channel-mean") return NormalizationMode::kChannelMeanGlobalScale;
  if (text == "global") return NormalizationMode::kGlobal;
  if (text == "channel") return NormalizationMode::kChannel;
  if (text == "none") return NormalizationMode::kNone;
  throw InputError("--normalize: expected channel-mean, global, channel or none, got '" + text + "'");
}

namespace {

// Calls visit(channel, value) for every observed entry.
template <typename Visit>
void for_each_observed(const std::vector<const RowMatrix*>& data, Visit visit) {
  for (const RowMatrix* x : data) {
    for (long t = 0; t < x->rows(); ++t) {
      for (long c = 0; c < x->cols(); ++c) {
        const double v = (*x)(t, c);
        if (!std::isnan(v)) visit(c, v);
      }
    }
  }
}

// The unit moments are computed in: the largest magnitude, or 1 where everything is 0.
double unit_of(double magnitude) { return magnitude > 0 ? magnitude : 1.0; }

// The scale a spread gives: itself, or for a constant the magnitude (any positive scale maps a
// constant to 0; the magnitude keeps rounding noise about it at 1e-12 rather than amplified).
double scale_for(double sd, double magnitude) { return is_constant_spread(sd, magnitude) ? unit_of(magnitude) : sd; }

// sqrt(sum_i w_i x_i^2 / sum_i w_i), in units of max |x_i| so that the squares stay finite.
double weighted_rms(const Eigen::VectorXd& x, const Eigen::VectorXd& weight) {
  const double unit = unit_of(x.cwiseAbs().maxCoeff());
  return unit * std::sqrt((x / unit).cwiseAbs2().cwiseProduct(weight).sum() / weight.sum());
}

}  // namespace

ChannelMoments ChannelMoments::of(const std::vector<const RowMatrix*>& data) {
  const long d = data.front()->cols();
  ChannelMoments m{Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d)};
  for_each_observed(data, [&](long c, double v) {
    m.magnitude(c) = std::max(m.magnitude(c), std::abs(v));
    m.count(c) += 1;
  });
  const Eigen::VectorXd unit = m.magnitude.unaryExpr([](double v) { return unit_of(v); });
  const Eigen::VectorXd n = m.count.cwiseMax(1.0);
  Eigen::VectorXd scaled_mean = Eigen::VectorXd::Zero(d);
  for_each_observed(data, [&](long c, double v) { scaled_mean(c) += v / unit(c); });
  scaled_mean = scaled_mean.cwiseQuotient(n);
  Eigen::VectorXd scaled_sq = Eigen::VectorXd::Zero(d);
  for_each_observed(data, [&](long c, double v) {
    const double deviation = v / unit(c) - scaled_mean(c);
    scaled_sq(c) += deviation * deviation;
  });
  m.mean = scaled_mean.cwiseProduct(unit);
  m.sd = scaled_sq.cwiseQuotient(n).cwiseSqrt().cwiseProduct(unit);
  return m;
}

Normalization Normalization::compute(const std::vector<const RowMatrix*>& data, NormalizationMode mode) {
  const long d = data.front()->cols();
  const ChannelMoments moments = ChannelMoments::of(data);
  Normalization n;
  n.offset = Eigen::VectorXd::Zero(d);
  n.scale = Eigen::VectorXd::Ones(d);
  const double magnitude = moments.magnitude.maxCoeff();
  switch (mode) {
    case NormalizationMode::kGlobal: {
      // One mean over all entries, and the spread about it: within channels plus between them.
      const double unit = unit_of(magnitude);
      const double mean = unit * (moments.mean / unit).cwiseProduct(moments.count).sum() / moments.count.sum();
      const Eigen::VectorXd offsets = moments.mean.array() - mean;
      const double sd = std::hypot(weighted_rms(moments.sd, moments.count), weighted_rms(offsets, moments.count));
      n.offset.setConstant(mean);
      n.scale.setConstant(scale_for(sd, magnitude));
      break;
    }
    case NormalizationMode::kChannelMeanGlobalScale:
      n.offset = moments.mean;
      n.scale.setConstant(scale_for(weighted_rms(moments.sd, moments.count), magnitude));  // the pooled sd
      break;
    case NormalizationMode::kChannel:
      n.offset = moments.mean;
      for (long c = 0; c < d; ++c) n.scale(c) = scale_for(moments.sd(c), moments.magnitude(c));
      break;
    case NormalizationMode::kNone: break;
  }
  return n;
}

RowMatrix Normalization::apply(const RowMatrix& raw) const {
  return ((raw.rowwise() - offset.transpose()).array().rowwise() / scale.transpose().array()).matrix();
}

RowMatrix Normalization::invert(const RowMatrix& normalised) const {
  return ((normalised.array().rowwise() * scale.transpose().array()).matrix().rowwise() + offset.transpose());
}

RowMatrix Normalization::invert_sd(const RowMatrix& normalised_sd) const {
  return (normalised_sd.array().rowwise() * scale.transpose().array()).matrix();
}

double Normalization::observed_log_scale(const RowMatrix& raw, long t) const {
  double sum = 0.0;
  for (long c = 0; c < raw.cols(); ++c) {
    if (!std::isnan(raw(t, c))) sum += std::log(scale(c));
  }
  return sum;
}

double Normalization::observed_log_scale(const RowMatrix& raw) const {
  double sum = 0.0;
  for (long t = 0; t < raw.rows(); ++t) sum += observed_log_scale(raw, t);
  return sum;
}

}  // namespace switchdyn
