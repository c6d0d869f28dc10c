#include "solvers/train/checkpoint.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "solvers/model/checked_file.h"
#include "solvers/model/model_io.h"

namespace switchdyn {
namespace {

constexpr const char* kMagic = "switchdyn-checkpoint";
// 2 adds the transition prior's centre (FitCheckpoint::transition_prior_centre), 3 the radii a
// rollback scales (FitCheckpoint::last_good_radii).
constexpr long kCheckpointFormatVersion = 3;

void put_double(std::string* out, double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, " %.17g", v);
  *out += buffer;
}

// "key N v_1 ... v_N" and a newline.
void put_counted(std::string* out, const char* key, const std::vector<double>& values) {
  *out += std::string(key) + " " + std::to_string(values.size());
  for (double v : values) put_double(out, v);
  *out += '\n';
}

void put_matrix(std::string* out, const char* key, const RowMatrix& m) {
  *out += key;
  for (long i = 0; i < m.size(); ++i) put_double(out, m.data()[i]);
  *out += '\n';
}

// Reads the checkpoint line by line; every error names the file and line.
class Reader {
 public:
  Reader(const std::string& text, const std::string& path) : path_(path) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) lines_.push_back(line);
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(located(path_, static_cast<long>(next_), message));
  }
  std::string line() {
    if (next_ >= lines_.size()) {
      next_ = lines_.size();
      fail("the file ends early: the checkpoint is truncated");
    }
    return lines_[next_++];
  }
  // The words of the next line, whose first must be `key`.
  std::istringstream keyed(const std::string& key) {
    std::istringstream words(line());
    std::string found;
    words >> found;
    if (found != key) fail("expected '" + key + "', found '" + found + "'");
    return words;
  }
  long integer(const std::string& key) {
    std::istringstream words = keyed(key);
    long value = 0;
    if (!(words >> value)) fail("expected an integer after '" + key + "'");
    return value;
  }
  std::vector<double> numbers(const std::string& key, long count) {
    std::istringstream words = keyed(key);
    std::vector<double> values(static_cast<size_t>(count));
    std::string word;
    for (long i = 0; i < count; ++i) {
      if (!(words >> word)) fail("expected " + std::to_string(count) + " numbers after '" + key + "', found " + std::to_string(i));
      char* end = nullptr;
      values[static_cast<size_t>(i)] = std::strtod(word.c_str(), &end);
      if (*end != '\0') fail("expected a number, found '" + word + "'");
    }
    return values;
  }
  // A line "key N v_1 ... v_N".
  std::vector<double> counted_numbers(const std::string& key) {
    std::istringstream words = keyed(key);
    long count = 0;
    if (!(words >> count) || count < 0) fail("expected a count after '" + key + "'");
    std::vector<double> values;
    for (long i = 0; i < count; ++i) {
      double v = 0;
      if (!(words >> v)) fail("expected " + std::to_string(count) + " numbers after '" + key + "'");
      values.push_back(v);
    }
    return values;
  }
  RowMatrix matrix(const std::string& key, long rows, long cols) {
    const std::vector<double> v = numbers(key, rows * cols);
    return Eigen::Map<const RowMatrix>(v.data(), rows, cols);
  }
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  std::string path_;
  std::vector<std::string> lines_;
  size_t next_ = 0;
};

}  // namespace

void save_checkpoint(const FitCheckpoint& cp, const std::string& path) {
  std::string out = std::string(kMagic) + " " + std::to_string(kCheckpointFormatVersion) + "\n";
  out += "next_round " + std::to_string(cp.next_round) + "\n";
  out += "failures " + std::to_string(cp.failures) + "\n";
  out += "rng " + cp.rng_state + "\n";
  put_counted(&out, "radii", cp.trust_radii);
  put_counted(&out, "last_good_radii", cp.last_good_radii);
  put_counted(&out, "prior_centre", cp.transition_prior_centre);
  out += "history " + std::to_string(cp.history.size()) + "\n";
  for (const RoundRecord& r : cp.history) {
    out += "round " + std::to_string(r.round);
    for (double v : {r.obs_sd, r.seconds, r.terms.reconstruction, r.terms.categorical_kl, r.terms.gaussian_kl}) put_double(&out, v);
    out += " " + std::to_string(r.terms.observed) + "\n";
  }
  out += "posteriors " + std::to_string(cp.posteriors.size()) + "\n";
  for (const VariationalParams& q : cp.posteriors) {
    out += "posterior " + std::to_string(q.mean.rows()) + " " + std::to_string(q.mean.cols()) + " " +
           std::to_string(q.state_prob.cols()) + "\n";
    put_matrix(&out, "mean", q.mean);
    put_matrix(&out, "log_sd", q.log_sd);
    put_matrix(&out, "state_prob", q.state_prob);
  }
  const std::string model = serialize_model(cp.model);
  long model_lines = 0;
  for (char c : model) model_lines += c == '\n';
  out += "model " + std::to_string(model_lines) + "\n" + model;
  char checksum[64];
  std::snprintf(checksum, sizeof checksum, "checksum %016" PRIx64 "\n", fnv1a64(out));
  write_file_atomically(path, out + checksum);
}

FitCheckpoint load_checkpoint(const std::string& path) {
  const std::string text = read_checked_file(path, "checkpoint file");

  const size_t at = text.rfind("checksum ", text.size() >= 2 ? text.size() - 2 : 0);
  if (text.rfind(std::string(kMagic) + " ", 0) != 0) {
    throw InputError(located(path, 1, "not a switchdyn checkpoint (the first line should be '" + std::string(kMagic) + " N')"));
  }
  Reader reader(text, path);
  const long version = reader.integer(kMagic);
  if (version > kCheckpointFormatVersion) {
    throw InputError(located(path, 1, "checkpoint format version " + std::to_string(version) +
                                          " is newer than this switchdyn reads (" + std::to_string(kCheckpointFormatVersion) + ")"));
  }
  if (at == std::string::npos || (at > 0 && text[at - 1] != '\n')) {
    throw InputError(path + ": no checksum line at the end: the checkpoint is truncated");
  }
  char expected[32];
  std::snprintf(expected, sizeof expected, "%016" PRIx64, fnv1a64(text.substr(0, at)));
  if (text.compare(at + 9, 16, expected) != 0) throw InputError(path + ": checksum mismatch: the checkpoint is corrupted");

  FitCheckpoint cp;
  cp.next_round = static_cast<int>(reader.integer("next_round"));
  cp.failures = static_cast<int>(reader.integer("failures"));
  {
    std::string rng = reader.line();
    if (rng.rfind("rng ", 0) != 0) reader.fail("expected 'rng'");
    cp.rng_state = rng.substr(4);
  }
  cp.trust_radii = reader.counted_numbers("radii");
  // Before version 3 a checkpoint after a rolled-back round resumed from the scaled radii.
  cp.last_good_radii = version >= 3 ? reader.counted_numbers("last_good_radii") : cp.trust_radii;
  if (version >= 2) cp.transition_prior_centre = reader.counted_numbers("prior_centre");  // 1: a fit without the prior
  const long rounds = reader.integer("history");
  for (long i = 0; i < rounds; ++i) {
    std::istringstream words = reader.keyed("round");
    RoundRecord r;
    if (!(words >> r.round >> r.obs_sd >> r.seconds >> r.terms.reconstruction >> r.terms.categorical_kl >>
          r.terms.gaussian_kl >> r.terms.observed)) {
      reader.fail("expected a round: number, obs_sd, seconds, three ELBO terms and a count");
    }
    cp.history.push_back(r);
  }
  const long sequences = reader.integer("posteriors");
  for (long n = 0; n < sequences; ++n) {
    std::istringstream words = reader.keyed("posterior");
    long frames = 0, latent = 0, states = 0;
    if (!(words >> frames >> latent >> states) || frames < 0 || latent < 1 || states < 1) reader.fail("expected T K S");
    VariationalParams q;
    q.mean = reader.matrix("mean", frames, latent);
    q.log_sd = reader.matrix("log_sd", frames, latent);
    q.state_prob = reader.matrix("state_prob", frames, states);
    cp.posteriors.push_back(std::move(q));
  }
  const long model_lines = reader.integer("model");
  std::string model;
  for (long i = 0; i < model_lines; ++i) model += reader.line() + "\n";
  cp.model = deserialize_model(model, path + " (its model)");
  return cp;
}

}  // namespace switchdyn
