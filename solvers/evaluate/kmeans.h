#pragma once
// k-means clustering of points (rows), Lloyd's iterations from k-means++ seeds (Arthur &
// Vassilvitskii 2007), several restarts, the lowest inertia kept. The baseline segmenters'
// first method and the start of both of their HMMs.

#include <cstdint>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

struct KMeansOptions {
  int clusters = 4;
  int restarts = 5;     // independent seedings; the lowest inertia wins
  int iterations = 100;  // Lloyd iterations per restart, at most
  uint64_t seed = 0;
};

struct KMeansResult {
  std::vector<int> labels;  // cluster of each point, in [0, clusters)
  RowMatrix centres;        // clusters x F
  double inertia = 0.0;     // sum of squared distances to the assigned centres
};

// Points are the rows of an N x F matrix (N >= 1, no NaN). Deterministic for a seed.
KMeansResult kmeans(const RowMatrix& points, const KMeansOptions& options);

}  // namespace switchdyn
