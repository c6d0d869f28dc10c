#include "bench/workloads.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "datasets/csv.h"
#include "datasets/motion_file.h"

namespace switchdyn::bench {

long Workload::train_frames() const {
  long n = 0;
  for (const Sequence& s : train) n += s.num_frames();
  return n;
}

const std::vector<SyntheticShape>& paper_shapes() {
  // name, sequences, T range, total frames, D, K, S, test sequences
  static const std::vector<SyntheticShape> shapes = {
      {"salsa-sized", 14, 200, 571, 6002, 57, 10, 3, 3},
      {"walking-sized", 32, 150, 450, 9986, 93, 5, 2, 4},
      {"golf-sized", 26, 100, 400, 6976, 93, 10, 4, 4},
  };
  return shapes;
}

SyntheticShape shape_named(const std::string& name) {
  for (const SyntheticShape& s : paper_shapes()) {
    if (s.name == name) return s;
  }
  // recording-<N>k: one recording of N thousand frames, 6 channels, K = 2, S = 2 (the memory
  // rows of issue 26).
  const std::string prefix = "recording-";
  if (name.rfind(prefix, 0) == 0 && name.size() > prefix.size() + 1 && name.back() == 'k') {
    const std::string count = name.substr(prefix.size(), name.size() - prefix.size() - 1);
    if (count.find_first_not_of("0123456789") == std::string::npos) {
      SyntheticShape s;
      s.name = name;
      s.total_frames = 1000L * std::stol(count);
      s.min_frames = s.max_frames = static_cast<int>(s.total_frames);
      s.channels = 6;
      s.test_sequences = 1;
      s.test_frames = 1000;
      return s;
    }
  }
  throw std::invalid_argument("unknown workload '" + name + "'");
}

Sequence synthetic_motion(int frames, int channels, uint64_t seed, const std::string& name) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  constexpr int kRegimes = 3, kHarmonics = 2;
  constexpr double kCyclesPerFrame[kRegimes] = {1.0 / 36, 1.0 / 18, 1.0 / 60};  // walk, run, turn
  constexpr double kBlendFrames = 12.0, kNoiseSd = 0.01;
  // Per regime, channel and harmonic: amplitude and phase. The same generator seed for every
  // sequence of a workload keeps the "skeleton" shared; only the regime schedule differs.
  std::mt19937_64 body(7);
  std::vector<double> amplitude(kRegimes * channels * kHarmonics), phase(amplitude.size()), offset(channels);
  for (int d = 0; d < channels; ++d) offset[d] = normal(body);
  for (size_t i = 0; i < amplitude.size(); ++i) {
    amplitude[i] = (i % kHarmonics == 0 ? 1.0 : 0.3) * std::abs(normal(body));
    phase[i] = 2 * M_PI * uniform(body);
  }
  Sequence s;
  s.name = name;
  s.frame_rate = 30.0;
  for (int d = 0; d < channels; ++d) s.columns.push_back("j" + std::to_string(d / 3) + "_" + "xyz"[d % 3]);
  s.values.resize(frames, channels);
  int regime = static_cast<int>(rng() % kRegimes), previous = regime;
  int next_switch = 40 + static_cast<int>(rng() % 80), since_switch = 1000;
  double angle = 2 * M_PI * uniform(rng);
  for (int t = 0; t < frames; ++t) {
    if (t == next_switch) {
      previous = regime;
      regime = (regime + 1 + static_cast<int>(rng() % (kRegimes - 1))) % kRegimes;
      next_switch = t + 40 + static_cast<int>(rng() % 80);
      since_switch = 0;
    }
    const double blend = std::min(1.0, since_switch++ / kBlendFrames);
    angle += 2 * M_PI * (blend * kCyclesPerFrame[regime] + (1 - blend) * kCyclesPerFrame[previous]);
    for (int d = 0; d < channels; ++d) {
      double v = offset[d];
      for (int h = 0; h < kHarmonics; ++h) {
        const size_t now = (regime * channels + d) * kHarmonics + h, before = (previous * channels + d) * kHarmonics + h;
        v += blend * amplitude[now] * std::sin((h + 1) * angle + phase[now]) +
             (1 - blend) * amplitude[before] * std::sin((h + 1) * angle + phase[before]);
      }
      s.values(t, d) = v + kNoiseSd * normal(rng);
    }
  }
  return s;
}

namespace {

// Lengths uniform in [lo, hi], then nudged so they sum to exactly `total`.
std::vector<int> sequence_lengths(int count, int lo, int hi, long total, std::mt19937_64* rng) {
  std::uniform_int_distribution<int> pick(lo, hi);
  std::vector<int> lengths(count);
  long sum = 0;
  for (int& n : lengths) sum += (n = pick(*rng));
  for (int i = 0; total > 0 && sum != total; i = (i + 1) % count) {
    if (sum < total && lengths[i] < hi) ++lengths[i], ++sum;
    if (sum > total && lengths[i] > lo) --lengths[i], --sum;
  }
  return lengths;
}

}  // namespace

Workload synthetic_workload(const SyntheticShape& shape, int repeat, uint64_t seed) {
  Workload w;
  w.name = shape.name + (repeat > 1 ? " x" + std::to_string(repeat) : "");
  w.source = "synthetic";
  w.config.num_states = shape.states;
  w.config.latent_dim = shape.latent_dim;
  w.config.lags = {1, 2};
  std::mt19937_64 rng(seed);
  int index = 0;
  for (int r = 0; r < repeat; ++r) {
    for (int n : sequence_lengths(shape.sequences, shape.min_frames, shape.max_frames, shape.total_frames, &rng)) {
      w.train.push_back(synthetic_motion(n, shape.channels, rng(), "train" + std::to_string(index++)));
    }
  }
  std::uniform_int_distribution<int> pick(shape.min_frames, shape.max_frames);
  for (int i = 0; i < shape.test_sequences; ++i) {
    const int frames = shape.test_frames > 0 ? shape.test_frames : pick(rng);
    w.test.push_back(synthetic_motion(frames, shape.channels, rng(), "test" + std::to_string(i)));
  }
  return w;
}

Workload pendulum_workload(const std::string& shared) {
  Workload w;
  const std::string dir = shared + "/pendulum";
  if (!std::filesystem::exists(dir + "/train.csv")) return w;
  w.name = "pendulum";
  w.source = "shared pendulum/train.csv, test.csv";
  w.train = {read_csv_sequence(dir + "/train.csv")};
  w.test = {read_csv_sequence(dir + "/test.csv")};
  return w;  // default ModelConfig: the paper's pendulum settings
}

namespace {

Workload bvh_workload(const std::string& name, const std::vector<std::string>& train, const std::vector<std::string>& test,
                      const ModelConfig& config) {
  Workload w;
  for (const auto& path : train) {
    if (!std::filesystem::exists(path)) return w;
  }
  for (const auto& path : test) {
    if (!std::filesystem::exists(path)) return w;
  }
  LoadOptions options;
  options.preprocess.root_relative = true;  // 30 fps by default
  for (const auto& path : train) w.train.push_back(load_motion_file(path, options));
  for (const auto& path : test) w.test.push_back(load_motion_file(path, options));
  w.name = name;
  w.config = config;
  return w;
}

}  // namespace

Workload cmu_walking_workload(const std::string& shared) {
  const std::string dir = shared + "/cmu/";
  ModelConfig config;
  config.latent_dim = 5;
  config.num_states = 2;
  Workload w = bvh_workload("CMU 35 walk+run", {dir + "35_01.bvh", dir + "35_17.bvh"}, {dir + "35_02.bvh", dir + "35_23.bvh"},
                            config);
  w.source = "shared cmu/35_01,35_17 (train) 35_02,35_23 (test), root-relative, 30 fps";
  return w;
}

Workload cmu_golf_workload(const std::string& shared) {
  const std::string path = shared + "/cmu/64_29.bvh";
  ModelConfig config;
  config.latent_dim = 10;
  config.num_states = 4;
  Workload w = bvh_workload("CMU 64_29 golf", {path}, {}, config);
  if (w.train.empty()) return w;
  // One swing: the first 70% trains, the rest tests.
  Sequence all = w.train.front();
  const int split = all.num_frames() * 7 / 10;
  Sequence test = all;
  w.train.front().values = all.values.topRows(split);
  test.values = all.values.bottomRows(all.num_frames() - split);
  test.name = all.name + "_test";
  w.test = {test};
  w.source = "shared cmu/64_29 (first 70% train, rest test), root-relative, 30 fps";
  return w;
}

}  // namespace switchdyn::bench
