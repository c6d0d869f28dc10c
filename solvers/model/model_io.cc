#include "solvers/model/model_io.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "solvers/model/checked_file.h"

namespace switchdyn {
namespace {

constexpr const char* kMagic = "switchdyn-model";

// The reader refuses a non-finite number, so the writer does too: a model that could not be
// read back is never written.
std::string format_double(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("model: refusing to write a non-finite parameter (" + std::to_string(v) + ")");
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

void write_block(std::ostringstream& out, const std::string& key, int index, const std::vector<double>& values) {
  out << key << ' ' << index << ' ' << values.size();
  for (double v : values) out << ' ' << format_double(v);
  out << '\n';
}

void write_vector(std::ostringstream& out, const std::string& key, const Eigen::VectorXd& values) {
  out << key << ' ' << values.size();
  for (double v : values) out << ' ' << format_double(v);
  out << '\n';
}

// Reads the model text line by line, reporting errors as "FILE:LINE: ...".
class ModelReader {
 public:
  ModelReader(const std::string& text, std::string source) : source_(std::move(source)) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) lines_.push_back(line);
  }

  [[noreturn]] void fail(long line, const std::string& message) const { throw InputError(located(source_, line, message)); }

  const std::vector<std::string>& lines() const { return lines_; }

  static std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    std::string w;
    while (in >> w) out.push_back(w);
    return out;
  }

  double number(const std::string& word, long line) const {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(v)) fail(line, "expected a finite number, found '" + word + "'");
    return v;
  }

  long integer(const std::string& word, long line) const {
    char* end = nullptr;
    const long v = std::strtol(word.c_str(), &end, 10);
    if (end == word.c_str() || *end != '\0') fail(line, "expected an integer, found '" + word + "'");
    return v;
  }

  std::vector<double> numbers(const std::vector<std::string>& w, size_t from, long line) const {
    std::vector<double> out;
    for (size_t i = from; i < w.size(); ++i) out.push_back(number(w[i], line));
    return out;
  }

 private:
  std::string source_;
  std::vector<std::string> lines_;
};

std::vector<double> flattened(const Eigen::MatrixXd& m) {
  std::vector<double> out;
  for (long r = 0; r < m.rows(); ++r) {
    for (long c = 0; c < m.cols(); ++c) out.push_back(m(r, c));
  }
  return out;
}

Eigen::MatrixXd unflattened(const std::vector<double>& v, long rows, long cols) {
  Eigen::MatrixXd m(rows, cols);
  for (long r = 0; r < rows; ++r) {
    for (long c = 0; c < cols; ++c) m(r, c) = v[static_cast<size_t>(r * cols + c)];
  }
  return m;
}

void write_state_layer(std::ostringstream& out, const ArHmm& layer) {
  if (layer.empty()) return;
  out << "state_layer_dims " << layer.dims() << '\n';
  write_block(out, "state_layer_centre", 0, std::vector<double>(layer.centre.data(), layer.centre.data() + layer.centre.size()));
  write_block(out, "state_layer_scale", 0, std::vector<double>(layer.scale.data(), layer.scale.data() + layer.scale.size()));
  for (int i = 0; i < layer.dims(); ++i) write_block(out, "state_layer_basis", i, flattened(layer.basis.row(i)));
  for (int s = 0; s < layer.num_states(); ++s) write_block(out, "state_layer_dynamics", s, flattened(layer.dynamics[s]));
  for (int s = 0; s < layer.num_states(); ++s) write_block(out, "state_layer_noise", s, flattened(layer.noise_factor[s]));
  for (int s = 0; s < layer.num_states(); ++s) write_block(out, "state_layer_transition", s, flattened(layer.transition.row(s)));
  write_block(out, "state_layer_initial", 0, flattened(layer.initial.transpose()));
}

// The state layer's blocks, each flattened row-major, sized from its dimension P.
struct StateLayerBlocks {
  std::vector<std::vector<double>> centre, scale, basis, dynamics, noise, transition, initial;
  StateLayerBlocks(int p, int d, int s)
      : centre(1, std::vector<double>(d)), scale(1, std::vector<double>(d)), basis(p, std::vector<double>(d)), dynamics(s, std::vector<double>(p * (p + 1))),
        noise(s, std::vector<double>(p * p)), transition(s, std::vector<double>(s)), initial(1, std::vector<double>(s)) {}
  std::vector<std::vector<double>>* of(const std::string& key) {
    if (key == "state_layer_centre") return &centre;
    if (key == "state_layer_scale") return &scale;
    if (key == "state_layer_basis") return &basis;
    if (key == "state_layer_dynamics") return &dynamics;
    if (key == "state_layer_noise") return &noise;
    if (key == "state_layer_transition") return &transition;
    if (key == "state_layer_initial") return &initial;
    return nullptr;
  }
  ArHmm layer() const {
    const long p = static_cast<long>(basis.size()), d = static_cast<long>(centre[0].size()), s = static_cast<long>(initial[0].size());
    ArHmm out;
    out.centre = Eigen::Map<const Eigen::VectorXd>(centre[0].data(), d);
    out.scale = Eigen::Map<const Eigen::VectorXd>(scale[0].data(), d);
    out.basis.resize(p, d);
    for (long i = 0; i < p; ++i) out.basis.row(i) = Eigen::Map<const Eigen::RowVectorXd>(basis[i].data(), d);
    for (long k = 0; k < s; ++k) {
      out.dynamics.push_back(unflattened(dynamics[k], p, p + 1));
      out.noise_factor.push_back(unflattened(noise[k], p, p));
    }
    out.transition.resize(s, s);
    for (long k = 0; k < s; ++k) out.transition.row(k) = Eigen::Map<const Eigen::RowVectorXd>(transition[k].data(), s);
    out.initial = Eigen::Map<const Eigen::VectorXd>(initial[0].data(), s);
    return out;
  }
};

}  // namespace

std::string serialize_model(const Model& model) {
  const GenerativeParams& p = model.params;
  const ModelConfig& c = p.config;
  std::ostringstream out;
  out << kMagic << ' ' << kModelFormatVersion << '\n';
  out << "library_version " << model.library_version << '\n';
  out << "seed " << model.seed << '\n';
  out << "fit_options " << model.fit_options << '\n';
  out << "training_frames " << model.training_frames << '\n';
  out << "frame_rate " << format_double(model.frame_rate) << '\n';
  out << "states " << c.num_states << '\n';
  out << "latent " << c.latent_dim << '\n';
  out << "lags " << format_lags(c.lags) << '\n';
  out << "transition " << to_string(c.transition) << '\n';
  out << "switching " << to_string(c.switching) << '\n';
  out << "emission_group_size " << c.emission_group_size << '\n';
  out << "channels " << p.num_channels << '\n';
  for (const std::string& name : model.columns) out << "column " << name << '\n';
  write_vector(out, "normalization_offset", model.normalization.offset);
  write_vector(out, "normalization_scale", model.normalization.scale);
  out << "obs_sd " << format_double(p.obs_sd) << '\n';
  if (model.carry_sd.size() > 0) write_vector(out, "carry_sd", model.carry_sd);
  out << "error_autocorrelation " << format_double(model.error_autocorrelation) << '\n';
  for (int g = 0; g < p.num_groups(); ++g) write_block(out, "emission", g, p.emission[g]);
  for (int s = 0; s < c.num_states; ++s) write_block(out, "transition_weights", s, p.transition[s]);
  for (int s = 0; s < c.num_states; ++s) write_block(out, "switch_weights", s, p.switch_weights[s]);
  for (int s = 0; s < c.num_states; ++s) write_block(out, "switch_bias", s, p.switch_bias[s]);
  write_block(out, "initial_state_logits", 0, p.initial_state_logits);
  for (int t = 0; t < c.max_lag(); ++t) write_block(out, "initial_latent", t, p.initial_latent[t]);
  write_state_layer(out, model.state_layer);
  std::string body = out.str();
  char checksum[64];
  std::snprintf(checksum, sizeof checksum, "checksum %016" PRIx64 "\n", fnv1a64(body));
  return body + checksum;
}

Model deserialize_model(const std::string& text, const std::string& source) {
  ModelReader reader(text, source);
  const auto& lines = reader.lines();
  if (lines.empty()) reader.fail(0, "empty file, expected a switchdyn model");
  const auto header = ModelReader::words(lines[0]);
  if (header.size() != 2 || header[0] != kMagic) reader.fail(1, "not a switchdyn model file (first line should be '" + std::string(kMagic) + " N')");
  const long version = reader.integer(header[1], 1);
  if (version > kModelFormatVersion) {
    reader.fail(1, "model format version " + std::to_string(version) + " is newer than this switchdyn reads (" +
                       std::to_string(kModelFormatVersion) + "); upgrade switchdyn");
  }
  if (version < 1) reader.fail(1, "invalid model format version " + std::to_string(version));

  // Checksum: the last line covers every byte before it.
  const size_t checksum_at = text.rfind("checksum ");
  if (checksum_at == std::string::npos || lines.back().rfind("checksum ", 0) != 0) {
    reader.fail(static_cast<long>(lines.size()), "no checksum line at the end: the file is truncated");
  }
  const std::string expected = text.substr(checksum_at + 9, 16);
  char actual[32];
  std::snprintf(actual, sizeof actual, "%016" PRIx64, fnv1a64(text.substr(0, checksum_at)));
  if (expected != actual) reader.fail(static_cast<long>(lines.size()), "checksum mismatch: the file is corrupted or was edited");

  std::map<std::string, std::pair<std::string, long>> scalars;
  std::vector<std::pair<std::vector<std::string>, long>> blocks;
  Model model;
  for (size_t i = 1; i + 1 < lines.size(); ++i) {
    const long line = static_cast<long>(i) + 1;
    const auto w = ModelReader::words(lines[i]);
    if (w.empty()) continue;
    if (w[0] == "column") {
      model.columns.push_back(lines[i].substr(7));
    } else if (w[0] == "fit_options") {
      model.fit_options = lines[i].size() > 12 ? lines[i].substr(12) : "";
    } else if (w.size() == 2) {
      scalars[w[0]] = {w[1], line};
    } else {
      blocks.push_back({w, line});
    }
  }
  auto scalar = [&](const std::string& key) -> std::pair<std::string, long> {
    auto it = scalars.find(key);
    if (it == scalars.end()) reader.fail(0, "missing field '" + key + "'");
    return it->second;
  };
  auto integer = [&](const std::string& key) {
    const auto [word, line] = scalar(key);
    return reader.integer(word, line);
  };

  ModelConfig c;
  c.num_states = static_cast<int>(integer("states"));
  c.latent_dim = static_cast<int>(integer("latent"));
  c.emission_group_size = static_cast<int>(integer("emission_group_size"));
  try {
    c.lags = parse_lags(scalar("lags").first);
    c.transition = parse_transition_type(scalar("transition").first);
    c.switching = parse_switch_type(scalar("switching").first);
    c.validate();
  } catch (const InputError& e) {
    reader.fail(0, std::string("invalid configuration: ") + e.what());
  }
  const int channels = static_cast<int>(integer("channels"));
  if (channels < 1) reader.fail(scalar("channels").second, "channels must be >= 1");
  if (static_cast<int>(model.columns.size()) != channels) {
    reader.fail(0, "declares " + std::to_string(channels) + " channels but names " + std::to_string(model.columns.size()));
  }
  model.library_version = scalar("library_version").first;
  model.seed = std::strtoull(scalar("seed").first.c_str(), nullptr, 10);
  model.training_frames = integer("training_frames");
  model.frame_rate = reader.number(scalar("frame_rate").first, scalar("frame_rate").second);
  model.params = GenerativeParams::zeros(c, channels);
  model.params.obs_sd = reader.number(scalar("obs_sd").first, scalar("obs_sd").second);
  if (version >= 3) {
    const auto [word, line] = scalar("error_autocorrelation");
    model.error_autocorrelation = reader.number(word, line);
    if (!(std::abs(model.error_autocorrelation) < 1.0)) reader.fail(line, "error_autocorrelation must lie in (-1, 1), found " + word);
  }
  GenerativeParams& p = model.params;

  auto assign = [&](const std::vector<std::string>& w, long line, std::vector<std::vector<double>>& target) {
    if (w.size() < 3) reader.fail(line, "block '" + w[0] + "' is missing its index and size");
    const long index = reader.integer(w[1], line), size = reader.integer(w[2], line);
    if (index < 0 || index >= static_cast<long>(target.size())) {
      reader.fail(line, "block '" + w[0] + "' index " + w[1] + " out of range (0.." + std::to_string(target.size() - 1) + ")");
    }
    if (size != static_cast<long>(target[index].size()) || static_cast<long>(w.size()) != 3 + size) {
      reader.fail(line, "block '" + w[0] + " " + w[1] + "' should hold " + std::to_string(target[index].size()) +
                            " values, found " + std::to_string(w.size() - 3));
    }
    target[index] = reader.numbers(w, 3, line);
  };
  std::vector<std::vector<double>> initial_state{p.initial_state_logits};
  std::unique_ptr<StateLayerBlocks> layer;
  if (scalars.count("state_layer_dims")) {
    const long dims = integer("state_layer_dims");
    if (dims < 1 || dims > channels) reader.fail(scalar("state_layer_dims").second, "state_layer_dims must lie in 1.." + std::to_string(channels));
    layer = std::make_unique<StateLayerBlocks>(static_cast<int>(dims), channels, c.num_states);
  }
  std::map<std::string, int> seen;
  for (const auto& [w, line] : blocks) {
    const std::string& key = w[0];
    ++seen[key];
    if (key == "emission") assign(w, line, p.emission);
    else if (key == "transition_weights") assign(w, line, p.transition);
    else if (key == "switch_weights") assign(w, line, p.switch_weights);
    else if (key == "switch_bias") assign(w, line, p.switch_bias);
    else if (key == "initial_state_logits") assign(w, line, initial_state);
    else if (key == "initial_latent") assign(w, line, p.initial_latent);
    else if (layer && layer->of(key)) assign(w, line, *layer->of(key));
    else if (key == "normalization_offset" || key == "normalization_scale" || (key == "carry_sd" && version >= 2)) {
      const long size = reader.integer(w[1], line);
      if (size != channels || static_cast<long>(w.size()) != 2 + size) reader.fail(line, key + " should hold " + std::to_string(channels) + " values");
      const auto values = reader.numbers(w, 2, line);
      Eigen::VectorXd& target = key == "normalization_offset" ? model.normalization.offset
                                : key == "normalization_scale" ? model.normalization.scale
                                                               : model.carry_sd;
      target = Eigen::Map<const Eigen::VectorXd>(values.data(), size);
    } else {
      reader.fail(line, "unknown field '" + key + "'");
    }
  }
  p.initial_state_logits = initial_state[0];
  const std::map<std::string, int> expected_counts = {
      {"emission", p.num_groups()}, {"transition_weights", c.num_states}, {"switch_weights", c.num_states},
      {"switch_bias", c.num_states}, {"initial_state_logits", 1}, {"initial_latent", c.max_lag()},
      {"normalization_offset", 1}, {"normalization_scale", 1}};
  for (const auto& [key, count] : expected_counts) {
    if (seen[key] != count) reader.fail(0, "expected " + std::to_string(count) + " '" + key + "' lines, found " + std::to_string(seen[key]));
  }
  if (!(p.obs_sd > 0) || (model.normalization.scale.array() <= 0).any()) reader.fail(0, "obs_sd and normalization_scale must be positive");
  if (seen["carry_sd"] > 1) reader.fail(0, "expected at most one 'carry_sd' line, found " + std::to_string(seen["carry_sd"]));
  if (!(model.carry_sd.array() >= 0).all()) reader.fail(0, "carry_sd must be non-negative");
  if (layer) {
    for (const std::string key : {"state_layer_centre", "state_layer_scale", "state_layer_basis", "state_layer_dynamics", "state_layer_noise",
                                  "state_layer_transition", "state_layer_initial"}) {
      const int count = static_cast<int>(layer->of(key)->size());
      if (seen[key] != count) reader.fail(0, "expected " + std::to_string(count) + " '" + key + "' lines, found " + std::to_string(seen[key]));
    }
    model.state_layer = layer->layer();
    for (const Eigen::MatrixXd& l : model.state_layer.noise_factor) {
      if (!(l.diagonal().array() > 0).all()) reader.fail(0, "state_layer_noise must have a positive diagonal");
    }
    if (!(model.state_layer.scale.array() > 0).all()) reader.fail(0, "state_layer_scale must be positive");
  }
  return model;
}

void save_model(const Model& model, const std::string& path) { write_file_atomically(path, serialize_model(model)); }

Model load_model(const std::string& path) {
  return deserialize_model(read_checked_file(path, "model file"), path);
}

}  // namespace switchdyn
