#include "solvers/normalization.h"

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

ChannelMoments ChannelMoments::of(const std::vector<const RowMatrix*>& data) {
  const long d = data.front()->cols();
  ChannelMoments m{Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d)};
  for (const RowMatrix* x : data) {
    for (long t = 0; t < x->rows(); ++t) {
      for (long c = 0; c < d; ++c) {
        const double v = (*x)(t, c);
        if (std::isnan(v)) continue;
        m.sum(c) += v;
        m.sum_sq(c) += v * v;
        m.count(c) += 1;
      }
    }
  }
  return m;
}

Eigen::VectorXd ChannelMoments::mean() const { return sum.cwiseQuotient(count.cwiseMax(1.0)); }

Eigen::VectorXd ChannelMoments::variance() const {
  return (sum_sq.cwiseQuotient(count.cwiseMax(1.0)) - mean().cwiseAbs2()).cwiseMax(0.0);
}

Normalization Normalization::compute(const std::vector<const RowMatrix*>& data, NormalizationMode mode) {
  const long d = data.front()->cols();
  const ChannelMoments moments = ChannelMoments::of(data);
  const Eigen::VectorXd& sum = moments.sum;
  const Eigen::VectorXd& sum_sq = moments.sum_sq;
  const Eigen::VectorXd& count = moments.count;
  Normalization n;
  n.offset = Eigen::VectorXd::Zero(d);
  n.scale = Eigen::VectorXd::Ones(d);
  if (mode == NormalizationMode::kNone) return n;
  const double total = count.sum();
  const Eigen::VectorXd channel_mean = moments.mean();
  const Eigen::VectorXd channel_var = moments.variance();
  constexpr double kTinyScale = 1e-12;  // a constant channel keeps scale 1 rather than dividing by 0
  auto safe = [](double sd) { return sd > kTinyScale ? sd : 1.0; };
  switch (mode) {
    case NormalizationMode::kGlobal: {
      const double mean = sum.sum() / total;
      const double sd = std::sqrt(std::max(sum_sq.sum() / total - mean * mean, 0.0));
      n.offset.setConstant(mean);
      n.scale.setConstant(safe(sd));
      break;
    }
    case NormalizationMode::kChannelMeanGlobalScale: {
      n.offset = channel_mean;
      const double pooled_var = channel_var.cwiseProduct(count).sum() / total;
      n.scale.setConstant(safe(std::sqrt(pooled_var)));
      break;
    }
    case NormalizationMode::kChannel:
      n.offset = channel_mean;
      for (long c = 0; c < d; ++c) n.scale(c) = safe(std::sqrt(channel_var(c)));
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
