#include "datasets/hide.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/preprocess.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

// Random gaps can only land on entries not hidden yet; past this many tries per entry to hide
// the remaining observed entries are too scattered to reach the target, so hiding stops there.
constexpr long kAttemptsPerEntry = 64;

void check_options(const HideOptions& o) {
  if (!(o.fraction >= 0 && o.fraction < 1)) throw InputError("hide fraction: expected a value in [0, 1), found " + std::to_string(o.fraction));
  if (o.min_length < 1 || o.max_length < o.min_length) {
    throw InputError("gap length: expected 1 <= min <= max frames, found min " + std::to_string(o.min_length) + ", max " +
                     std::to_string(o.max_length));
  }
}

// Hides the observed, not yet hidden entries of one marker over frames [begin, end); returns
// how many it hid.
long hide_gap(HiddenSequence& h, long unit, int width, long begin, long end) {
  long hidden = 0;
  for (long f = begin; f < end; ++f) {
    for (int k = 0; k < width; ++k) {
      const long c = unit * width + k;
      double& v = h.sequence.values(f, c);
      if (std::isnan(v)) continue;
      v = std::numeric_limits<double>::quiet_NaN();
      h.mask(f, c) = true;
      ++hidden;
    }
  }
  return hidden;
}

}  // namespace

HiddenSequence hide_entries(const Sequence& sequence, const HideOptions& options) {
  check_options(options);
  HiddenSequence h;
  h.sequence = sequence;
  const long frames = sequence.values.rows();
  h.mask = HiddenMask::Constant(frames, sequence.values.cols(), false);
  h.num_observed = static_cast<long>((!sequence.values.array().isNaN()).count());
  const long target = std::lround(options.fraction * static_cast<double>(h.num_observed));
  if (target == 0 || frames == 0) return h;

  const int width = has_xyz_triplets(sequence.columns) ? 3 : 1;
  const long units = sequence.values.cols() / width;
  std::mt19937_64 random(options.seed);
  std::uniform_int_distribution<long> pick_unit(0, units - 1);
  std::uniform_int_distribution<long> pick_start(0, frames - 1);
  std::uniform_int_distribution<int> pick_length(options.min_length, options.max_length);
  const long max_attempts = kAttemptsPerEntry * (target + frames * units);
  for (long attempt = 0; attempt < max_attempts && h.num_hidden < target; ++attempt) {
    const long unit = pick_unit(random);
    const long begin = pick_start(random);
    const long end = std::min(frames, begin + pick_length(random));
    // The last gap is cut short where it would pass the target.
    for (long f = begin; f < end && h.num_hidden < target; ++f) h.num_hidden += hide_gap(h, unit, width, f, f + 1);
  }
  return h;
}

void write_hidden_entries(const std::string& path, const Sequence& original, const HiddenMask& mask) {
  if (mask.rows() != original.values.rows() || mask.cols() != original.values.cols()) {
    throw std::logic_error("write_hidden_entries: mask and sequence differ in shape");
  }
  std::string text = "frame,channel,value\n";
  char buffer[64];
  for (long f = 0; f < mask.rows(); ++f) {
    for (long c = 0; c < mask.cols(); ++c) {
      if (!mask(f, c)) continue;
      std::snprintf(buffer, sizeof buffer, "%ld,", f);
      text += buffer;
      text += original.columns[c];
      std::snprintf(buffer, sizeof buffer, ",%.17g\n", original.values(f, c));
      text += buffer;
    }
  }
  write_file_atomically(path, text);
}

std::vector<HiddenEntry> read_hidden_entries(const std::string& path, const Sequence& sequence) {
  std::map<std::string, int> channel;
  for (size_t c = 0; c < sequence.columns.size(); ++c) channel[sequence.columns[c]] = static_cast<int>(c);
  const std::string text = read_file_bytes(path);
  const std::vector<TextLine> lines = split_text_lines(text);
  std::vector<HiddenEntry> entries;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string_view line = trim_view(lines[i].text);
    if (line.empty()) continue;
    const size_t a = line.find(',');
    const size_t b = a == std::string_view::npos ? a : line.find(',', a + 1);
    if (b == std::string_view::npos) throw InputError(located(path, lines[i].number, "expected frame,channel,value, found '" + std::string(line) + "'"));
    const std::string frame(line.substr(0, a));
    const std::string name(line.substr(a + 1, b - a - 1));
    const std::string value(line.substr(b + 1));
    HiddenEntry e;
    const double f = expect_number(frame, path, lines[i].number, "a frame number");
    if (f < 0 || f >= sequence.values.rows() || f != std::floor(f)) throw InputError(located(path, lines[i].number, "frame " + frame + " is outside the sequence"));
    const auto found = channel.find(name);
    if (found == channel.end()) throw InputError(located(path, lines[i].number, "channel '" + name + "' is not a column of " + sequence.source));
    e.frame = static_cast<int>(f);
    e.channel = found->second;
    e.value = expect_number(value, path, lines[i].number, "a value");
    entries.push_back(e);
  }
  return entries;
}

}  // namespace switchdyn
