#pragma once
// Standardisation of the data before fitting. It is stored in the model, so predictions come
// back in the units the data was given in.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

enum class NormalizationMode {
  kChannelMeanGlobalScale,  // default: per-channel mean, one scale for all channels (keeps
                            // the relative sizes of the channels, which carry meaning in mocap)
  kGlobal,                  // one mean and one sd over all entries (the authors' code)
  kChannel,                 // per-channel mean and sd
  kNone,
};

std::string to_string(NormalizationMode mode);
NormalizationMode parse_normalization_mode(const std::string& text);

// Per-channel sums over the observed (non-NaN) entries of a set of T x D matrices.
struct ChannelMoments {
  Eigen::VectorXd sum, sum_sq, count;  // D each

  static ChannelMoments of(const std::vector<const RowMatrix*>& data);
  Eigen::VectorXd mean() const;      // 0 for a channel with no observed entry
  Eigen::VectorXd variance() const;  // population variance, clamped at 0
};

struct Normalization {
  Eigen::VectorXd offset;  // D: x_normalised = (x - offset) / scale
  Eigen::VectorXd scale;   // D, all > 0

  // From the observed entries of all sequences.
  static Normalization compute(const std::vector<const RowMatrix*>& data, NormalizationMode mode);
  RowMatrix apply(const RowMatrix& raw) const;
  RowMatrix invert(const RowMatrix& normalised) const;
  RowMatrix invert_sd(const RowMatrix& normalised_sd) const;
  // Sum of log scale_c over the observed (non-NaN) entries of row t of `raw` (or of every row):
  // what a log density of the normalised data loses to become one of the data in its units.
  double observed_log_scale(const RowMatrix& raw, long t) const;
  double observed_log_scale(const RowMatrix& raw) const;
};

}  // namespace switchdyn
