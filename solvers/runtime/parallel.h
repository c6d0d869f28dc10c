#pragma once
// Independent tasks on a few threads: the fitting rounds' per-sequence and per-state solves,
// and model selection's fits.

#include <functional>
#include <vector>

namespace switchdyn {

// Runs task(i) for i in [0, n) on up to `threads` threads, taking the tasks in index order
// (callers list the biggest first). After the first exception no further task starts; it is
// rethrown once the running ones have joined.
void parallel_for(int n, int threads, const std::function<void(int)>& task);

// Indices 0..n-1 by decreasing size (stable): the longest tasks start first, so threads finish
// together.
std::vector<int> biggest_first(const std::vector<long>& sizes);

}  // namespace switchdyn
