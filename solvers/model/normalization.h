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

// Per-channel moments of the observed (non-NaN) entries of a set of T x D matrices. They are
// computed in units of each channel's largest magnitude, in two passes (the mean, then the spread
// about it): a raw sum of squares overflows from about 1e154 and underflows below 1e-154, and
// subtracting the squared mean from it cancels a spread that is small beside the offset.
struct ChannelMoments {
  Eigen::VectorXd mean;       // D; 0 for a channel with no observed entry
  Eigen::VectorXd sd;         // D; population standard deviation
  Eigen::VectorXd magnitude;  // D; largest |x|
  Eigen::VectorXd count;      // D; observed entries

  static ChannelMoments of(const std::vector<const RowMatrix*>& data);
  Eigen::VectorXd variance() const { return sd.cwiseAbs2(); }  // finite for normalised data
};

// A spread this small beside the values' magnitude is rounding noise of a constant, not signal.
constexpr double kConstantRelativeSpread = 1e-12;
inline bool is_constant_spread(double sd, double magnitude) { return !(sd > kConstantRelativeSpread * magnitude); }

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
