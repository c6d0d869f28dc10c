#include "solvers/model/value_range.h"

#include <cmath>
#include <cstdio>

#include "datasets/errors.h"

namespace switchdyn {
namespace {

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

std::string where(const Sequence& s) { return s.source.empty() ? s.name : s.source; }

// The first entry (row-major) whose magnitude exceeds kMaxMagnitude; false when there is none.
bool find_out_of_range(const RowMatrix& values, long* frame, long* channel) {
  for (long t = 0; t < values.rows(); ++t) {
    for (long c = 0; c < values.cols(); ++c) {
      if (std::abs(values(t, c)) > kMaxMagnitude) {  // false for NaN, a missing entry
        *frame = t;
        *channel = c;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

void check_value_range(const Sequence& s) {
  long t = 0, c = 0;
  if (!find_out_of_range(s.values, &t, &c)) return;
  throw InputError(where(s) + ": channel '" + s.columns[c] + "', frame " + std::to_string(t) + ": value " +
                   short_number(s.values(t, c)) + " is outside the supported range (magnitude at most " +
                   short_number(kMaxMagnitude) + "); a corrupt cell or a spike?");
}

void check_channel_spread(const Sequence& s) {
  const ChannelMoments moments = ChannelMoments::of({&s.values});
  for (long c = 0; c < s.values.cols(); ++c) {
    const double sd = moments.sd(c);
    if (is_constant_spread(sd, moments.magnitude(c)) || sd >= kMinSpread) continue;
    throw InputError(where(s) + ": channel '" + s.columns[c] + "' varies by only " + short_number(sd) +
                     " (its sd); supported: an sd of at least " + short_number(kMinSpread) +
                     ", or a constant channel (convert the data to larger units)");
  }
}

void check_normalised_range(const Sequence& s, const RowMatrix& normalised) {
  long t = 0, c = 0;
  if (!find_out_of_range(normalised, &t, &c)) return;
  throw InputError(where(s) + ": channel '" + s.columns[c] + "', frame " + std::to_string(t) + ": value " +
                   short_number(s.values(t, c)) + " is " + short_number(std::abs(normalised(t, c))) +
                   " of the model's training spreads from its training mean, beyond the supported " + short_number(kMaxMagnitude) +
                   "; is the data in the units the model was fitted in?");
}

}  // namespace switchdyn
