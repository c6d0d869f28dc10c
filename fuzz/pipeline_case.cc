#include "fuzz/pipeline_case.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "tools/cli.h"

namespace switchdyn {
namespace {

namespace fs = std::filesystem;

// Reads the fuzzer's bytes as choices; past the end every choice is 0 (the simplest case), so
// short inputs are ordinary data and every input is a case.
class ByteChoices {
 public:
  ByteChoices(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  int byte() { return position_ < size_ ? data_[position_++] : 0; }
  // One of `count` choices.
  int pick(int count) { return byte() % count; }
  uint64_t seed() {
    uint64_t value = 0;
    for (int i = 0; i < 8; ++i) value = value * 131 + static_cast<uint64_t>(byte());
    return value;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
};

int max_lag_of(const std::string& lags) {
  int best = 1;
  std::stringstream in(lags);
  std::string part;
  while (std::getline(in, part, ',')) best = std::max(best, std::stoi(part));
  return best;
}

// The signal before scaling: `kind` picks its structure.
RowMatrix draw_signal(int kind, int frames, int channels, std::mt19937_64& random) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.05, 0.6);
  RowMatrix x(frames, channels);
  switch (kind) {
    case 0:  // sines of random frequency and phase, a little noise
      for (int d = 0; d < channels; ++d) {
        const double frequency = uniform(random), phase = 6.0 * uniform(random);
        for (int t = 0; t < frames; ++t) x(t, d) = std::sin(frequency * t + phase) + 0.01 * normal(random);
      }
      break;
    case 1:  // random walks
      for (int d = 0; d < channels; ++d) {
        double value = 0.0;
        for (int t = 0; t < frames; ++t) x(t, d) = value += normal(random);
      }
      break;
    case 2:  // every channel constant
      for (int d = 0; d < channels; ++d) x.col(d).setConstant(normal(random));
      break;
    case 3:  // noise with the first channel constant
      for (int t = 0; t < frames; ++t)
        for (int d = 0; d < channels; ++d) x(t, d) = normal(random);
      x.col(0).setConstant(1.0);
      break;
    case 4:  // each frame repeated three times
      for (int t = 0; t < frames; ++t)
        for (int d = 0; d < channels; ++d) x(t, d) = t % 3 == 0 ? normal(random) : x(t - 1, d);
      break;
    case 5:  // one distinct frame among identical ones
      x.setConstant(0.5);
      for (int d = 0; d < channels; ++d) x(frames / 2, d) = 1.5;
      break;
    case 6: {  // two distinct frames, alternating in runs (fewer distinct frames than states)
      const Eigen::RowVectorXd a = Eigen::RowVectorXd::Random(channels), b = Eigen::RowVectorXd::Random(channels);
      for (int t = 0; t < frames; ++t) x.row(t) = (t / 5) % 2 ? a : b;
      break;
    }
    default:  // white noise
      for (int t = 0; t < frames; ++t)
        for (int d = 0; d < channels; ++d) x(t, d) = normal(random);
  }
  return x;
}

constexpr int kExponents[] = {0, 0, 0, -300, -200, -100, -50, -10, 10, 50, 100, 154, 155, 200, 300, 307};

// Spikes: a few entries set to extreme magnitudes or denormals.
void add_spikes(int kind, RowMatrix* x, std::mt19937_64& random) {
  if (kind == 0 || x->size() == 0) return;
  constexpr double kSpikes[] = {1e155, -1e200, std::numeric_limits<double>::max(), 1e-310,
                                -std::numeric_limits<double>::max(), 4.9e-324, 1e100, -1e100};
  std::uniform_int_distribution<long> entry(0, x->size() - 1);
  for (int i = 0; i < kind; ++i) x->data()[entry(random)] = kSpikes[(kind + i) % 8];
}

// The missing pattern, `kind` 0 = none.
void hide_entries(int kind, RowMatrix* x, std::mt19937_64& random) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::bernoulli_distribution third(1.0 / 3.0);
  const long frames = x->rows(), channels = x->cols();
  for (long t = 0; t < frames; ++t) {
    for (long d = 0; d < channels; ++d) {
      bool hidden = false;
      switch (kind) {
        case 1: hidden = t % 4 == 1; break;                 // whole frames
        case 2: hidden = d == 0; break;                     // a whole channel
        case 3: hidden = (t + d) % 2 == 1; break;           // alternating
        case 4: hidden = third(random); break;              // scattered
        case 5: hidden = t != frames / 2; break;            // all but one frame
        case 6: hidden = true; break;                       // nothing observed
        case 7: hidden = t < frames / 2 && d % 2 == 0; break;  // a long gap in half the channels
        default: break;
      }
      if (hidden) (*x)(t, d) = nan;
    }
  }
}

std::string csv_text(const RowMatrix& x) {
  std::string text;
  for (long d = 0; d < x.cols(); ++d) text += (d ? ",c" : "c") + std::to_string(d);
  text += '\n';
  char cell[40];
  for (long t = 0; t < x.rows(); ++t) {
    for (long d = 0; d < x.cols(); ++d) {
      if (d) text += ',';
      if (std::isfinite(x(t, d))) {
        std::snprintf(cell, sizeof cell, "%.17g", x(t, d));
        text += cell;
      }
    }
    text += '\n';
  }
  return text;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write a fuzz case");
}

std::set<std::string> entries_under(const fs::path& dir) {
  std::set<std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) entries.insert(fs::relative(entry.path(), dir).string());
  return entries;
}

// A non-finite number written as text: nan, inf, infinity (any case, any sign), as a token.
bool has_non_finite_token(const std::string& text, std::string* token) {
  const auto is_word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (size_t i = 0; i < text.size();) {
    if (!is_word(text[i])) {
      ++i;
      continue;
    }
    size_t end = i;
    while (end < text.size() && is_word(text[end])) ++end;
    std::string word = text.substr(i, end - i);
    std::transform(word.begin(), word.end(), word.begin(), [](unsigned char c) { return std::tolower(c); });
    if (word == "nan" || word == "inf" || word == "infinity") {
      *token = text.substr(i, end - i);
      return true;
    }
    i = end;
  }
  return false;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class PipelineRunner {
 public:
  PipelineRunner(const PipelineCase& pipeline_case, const fs::path& dir) : case_(pipeline_case), dir_(dir) {}

  // Runs one command whose outputs are `output` (a file or folder under dir_) and checks the
  // property; returns its exit code.
  int run(const std::string& label, const std::string& command, std::vector<std::string> args, const std::string& output) {
    const std::set<std::string> before = entries_under(dir_);
    for (std::string& arg : args) {
      if (arg.rfind("@", 0) == 0) arg = (dir_ / arg.substr(1)).string();
    }
    const int code = run_command(command, args);
    outcome_.commands.push_back(label);
    outcome_.exit_codes.push_back(code);
    const std::set<std::string> after = entries_under(dir_);
    if (code != 0 && code != 1 && code != 2) fail(label, "exit code " + std::to_string(code));
    if (code != 0) {
      if (after != before) fail(label, "exited " + std::to_string(code) + " but left new files");
      return code;
    }
    if (!fs::exists(dir_ / output)) fail(label, "succeeded without writing " + output);
    for (const std::string& entry : after) {
      if (before.count(entry)) continue;
      if (entry != output && entry.rfind(output + "/", 0) != 0) fail(label, "wrote " + entry + " outside " + output);
      const fs::path path = dir_ / entry;
      if (!fs::is_regular_file(path) || path.extension() == ".png" || path.extension() == ".svg") continue;
      std::string token;
      if (has_non_finite_token(read_text(path), &token)) fail(label, entry + " holds the non-finite number '" + token + "'");
    }
    return code;
  }

  PipelineOutcome outcome() const { return outcome_; }

 private:
  [[noreturn]] void fail(const std::string& label, const std::string& what) const {
    throw PipelineViolation(label + ": " + what + " [" + case_.describe() + "]");
  }

  const PipelineCase& case_;
  fs::path dir_;
  PipelineOutcome outcome_;
};

}  // namespace

std::string PipelineCase::describe() const {
  std::string frames;
  for (const RowMatrix& x : sequences) frames += (frames.empty() ? "" : "+") + std::to_string(x.rows());
  const long channels = sequences.empty() ? 0 : sequences[0].cols();
  return std::to_string(sequences.size()) + " sequence(s) of " + frames + " frames x " + std::to_string(channels) +
         " channels; S=" + std::to_string(states) + " K=" + std::to_string(latent) + " lags " + lags + " " + transition +
         " " + switching + " seed " + std::to_string(seed) + "; signal " + std::to_string(signal) + " x1e" +
         std::to_string(scale_exponent) + " + 1e" + std::to_string(offset_exponent) + ", spikes " + std::to_string(spikes) +
         ", missing pattern " + std::to_string(missing_pattern);
}

bool PipelineCase::ordinary() const {
  const bool ordinary_signal = signal == 0 || signal == 1 || signal == 7;
  return ordinary_signal && scale_exponent == 0 && offset_exponent == 0 && spikes == 0 &&
         (missing_pattern == 0 || missing_pattern == 1 || missing_pattern == 4);
}

PipelineCase decode_pipeline_case(const uint8_t* data, size_t size) {
  ByteChoices choices(data, size);
  PipelineCase c;
  static const char* const kLags[] = {"1,2", "1", "2", "1,3"};
  static const char* const kTransitions[] = {"mlp", "gated", "linear"};
  static const int kStates[] = {2, 1, 3, 4, 8, 64};
  static const int kLatent[] = {2, 1, 3, 5, 10, 64};  // 64: past every transition's limit
  c.lags = kLags[choices.pick(4)];
  c.transition = kTransitions[choices.pick(3)];
  c.switching = choices.pick(4) == 3 ? "nonrecurrent" : "recurrent";
  c.states = kStates[choices.pick(6)];
  c.latent = kLatent[choices.pick(6)];
  if (c.states == 64 && c.latent > 3 && c.latent < 64) c.latent = 3;  // bounded time: 64 states, small latents
  const int num_sequences = 1 + choices.pick(3);
  const int channels = 1 + choices.pick(8);
  c.signal = choices.pick(8);
  c.scale_exponent = kExponents[choices.pick(16)];
  c.offset_exponent = kExponents[choices.pick(16)];
  c.spikes = choices.pick(4);
  c.missing_pattern = choices.pick(8);
  c.seed = choices.seed();
  std::mt19937_64 random(c.seed);
  const int min_frames = max_lag_of(c.lags) + 1;
  for (int n = 0; n < num_sequences; ++n) {
    const int length_choice = choices.byte();
    // A third of the sequences are as short as the lags allow.
    const int frames = length_choice % 3 == 0 ? min_frames : min_frames + length_choice % 200;
    RowMatrix x = draw_signal(c.signal, frames, channels, random);
    const double offset = c.scale_exponent == c.offset_exponent ? 0.0 : std::pow(10.0, c.offset_exponent);
    x = x.array() * std::pow(10.0, c.scale_exponent) + offset;
    add_spikes(c.spikes, &x, random);
    hide_entries(c.missing_pattern, &x, random);
    c.sequences.push_back(std::move(x));
  }
  return c;
}

std::vector<uint8_t> ordinary_case_bytes(uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<uint8_t> bytes(40);
  for (uint8_t& b : bytes) b = static_cast<uint8_t>(random());
  // The order of decode_pipeline_case's choices: lags, transition, switching, states, latent,
  // sequences, channels, signal, scale, offset, spikes, missing pattern, seed, lengths.
  bytes[3] %= 5;                                          // S: not 64
  bytes[4] %= 5;                                          // K: not 256
  bytes[7] = static_cast<uint8_t>(8 * (bytes[7] / 32) + (bytes[7] % 3 == 0 ? 0 : bytes[7] % 3 == 1 ? 1 : 7));
  bytes[8] = bytes[9] = bytes[10] = 0;                   // unit scale, no offset, no spikes
  bytes[11] = static_cast<uint8_t>(8 * (bytes[11] / 32) + (bytes[11] % 3 == 0 ? 0 : bytes[11] % 3 == 1 ? 1 : 4));
  for (int n = 20; n < 23; ++n) bytes[n] = static_cast<uint8_t>(40 + 3 * (bytes[n] % 50) + 1);  // 41..188 frames
  return bytes;
}

PipelineOutcome run_pipeline_case(const PipelineCase& c, const std::string& dir_name) {
  const fs::path dir(dir_name);
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  for (size_t n = 0; n < c.sequences.size(); ++n) {
    write_text(dir / "data" / ("s" + std::to_string(n) + ".csv"), csv_text(c.sequences[n]));
  }
  PipelineRunner runner(c, dir);
  const std::vector<std::string> data = {"--data", "@data", "--threads", "1", "--quiet"};
  const auto with = [&data](std::vector<std::string> args) {
    args.insert(args.end(), data.begin(), data.end());
    return args;
  };
  // A fixed frame rate: the state layer's durations and --segment-duration need one.
  const int fit = runner.run("fit", "fit",
                             with({"--model", "@m.sdm", "--states", std::to_string(c.states), "--latent",
                                   std::to_string(c.latent), "--lags", c.lags, "--transition", c.transition,
                                   "--advanced", "switching=" + c.switching, "prefit-rounds=1", "--seed", std::to_string(c.seed % 1000),
                                   "--max-rounds", "2", "--fps", "30"}),
                             "m.sdm");
  if (fit != 0) return runner.outcome();
  const std::vector<std::string> model = {"--model", "@m.sdm", "--fps", "30"};
  const auto on_model = [&](std::vector<std::string> args) {
    args.insert(args.end(), model.begin(), model.end());
    return with(args);
  };
  runner.run("infer smoothed", "infer", on_model({"--out", "@smoothed", "--protocol", "smoothed"}), "smoothed");
  runner.run("infer filtered", "infer", on_model({"--out", "@filtered", "--protocol", "filtered"}), "filtered");
  runner.run("segment", "segment", on_model({"--out", "@segments"}), "segments");
  runner.run("impute", "impute", on_model({"--out", "@imputed"}), "imputed");
  runner.run("forecast", "forecast", on_model({"--out", "@forecast", "--steps", "3"}), "forecast");
  return runner.outcome();
}

}  // namespace switchdyn
