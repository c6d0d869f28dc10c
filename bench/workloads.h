#pragma once
// The benchmark workloads of the performance issue: smooth synthetic motion with exactly the
// shapes of the paper's data sets (sequence count, length range, channels, K, S, lags {1,2}),
// and the real shared data where it is present.

#include <cstdint>
#include <string>
#include <vector>

#include "ceres_model/model_config.h"
#include "datasets/sequence.h"

namespace switchdyn::bench {

struct Workload {
  std::string name;        // e.g. "walking-sized"
  std::string source;      // "synthetic" or the shared files it reads
  std::vector<Sequence> train, test;
  ModelConfig config;
  long train_frames() const;
};

// Shape of a synthetic workload: `sequences` training sequences with lengths uniform in
// [min_frames, max_frames] summing to exactly `total_frames` (0: whatever they sum to).
struct SyntheticShape {
  std::string name;
  int sequences = 1, min_frames = 100, max_frames = 100;
  long total_frames = 0;
  int channels = 3, latent_dim = 2, states = 2;
  int test_sequences = 2;
  int test_frames = 0;  // length of each test sequence; 0: drawn like the training ones
};

// The shapes: salsa-, walking- and golf-sized.
const std::vector<SyntheticShape>& paper_shapes();
SyntheticShape shape_named(const std::string& name);

// Motion of `channels` = 3 x joints values per frame: every joint follows a few harmonics of a
// phase whose speed switches between regimes (walk-, run-, turn-like), with smooth blends at
// the switches and a little measurement noise. Deterministic in `seed`.
Sequence synthetic_motion(int frames, int channels, uint64_t seed, const std::string& name);

// `repeat` > 1 multiplies the training sequences (fresh motion, same length distribution):
// the scaling runs.
Workload synthetic_workload(const SyntheticShape& shape, int repeat = 1, uint64_t seed = 1);

// Real data from `shared` (the shared datasets folder); empty name when the files are absent.
Workload pendulum_workload(const std::string& shared);
Workload cmu_walking_workload(const std::string& shared);
Workload cmu_golf_workload(const std::string& shared);

}  // namespace switchdyn::bench
