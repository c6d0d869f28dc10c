#include "solvers/runtime/distributed.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "datasets/errors.h"
#include "solvers/runtime/parallel.h"

namespace switchdyn {

void ProcessGroup::abort(int code) const { std::exit(code); }

bool launched_by_mpi() {
  // Open MPI's, PMIx's and Slurm's/MPICH's variables for the world size.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"}) {
    const char* value = std::getenv(name);
    if (value && std::atoi(value) > 1) return true;
  }
  return false;
}

std::vector<int> assign_to_ranks(const std::vector<long>& costs, int ranks) {
  std::vector<int> owner(costs.size(), 0);
  std::vector<long> load(ranks, 0);
  for (int n : biggest_first(costs)) {
    int best = 0;
    for (int r = 1; r < ranks; ++r) {
      if (load[r] < load[best]) best = r;
    }
    owner[n] = best;
    load[best] += costs[n];
  }
  return owner;
}

void share_by_owner(const ProcessGroup& group, const std::vector<int>& owner,
                    const std::function<std::vector<ValueSpan>(int)>& spans_of) {
  if (group.size() <= 1) return;
  const int items = static_cast<int>(owner.size());
  std::vector<std::vector<ValueSpan>> spans(items);
  std::vector<long> counts(group.size(), 0);
  for (int i = 0; i < items; ++i) {
    spans[i] = spans_of(i);
    for (const ValueSpan& span : spans[i]) counts[owner[i]] += span.size;
  }
  std::vector<long> offset(group.size(), 0);
  for (int r = 1; r < group.size(); ++r) offset[r] = offset[r - 1] + counts[r - 1];
  std::vector<double> buffer(offset.back() + counts.back());
  // Each rank's part holds its items' spans in item order.
  std::vector<long> at = offset;
  std::vector<long> item_at(items);
  for (int i = 0; i < items; ++i) {
    item_at[i] = at[owner[i]];
    for (const ValueSpan& span : spans[i]) at[owner[i]] += span.size;
  }
  for (int i = 0; i < items; ++i) {
    if (owner[i] != group.rank()) continue;
    long k = item_at[i];
    for (const ValueSpan& span : spans[i]) k = std::copy(span.data, span.data + span.size, buffer.begin() + k) - buffer.begin();
  }
  group.gather(&buffer, counts);
  for (int i = 0; i < items; ++i) {
    if (owner[i] == group.rank()) continue;
    long k = item_at[i];
    for (const ValueSpan& span : spans[i]) {
      std::copy(buffer.begin() + k, buffer.begin() + k + span.size, span.data);
      k += span.size;
    }
  }
}

double fingerprint(const std::vector<const double*>& blocks, const std::vector<long>& sizes, const std::string& text) {
  // FNV-1a over the bytes: any difference in a value, its position or the text changes it.
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, size_t bytes) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (size_t b = 0; b < blocks.size(); ++b) {
    mix(&sizes[b], sizeof(long));
    mix(blocks[b], sizeof(double) * sizes[b]);
  }
  mix(text.data(), text.size());
  return static_cast<double>(h >> 12);  // 52 bits: exact in a double
}

void check_same_on_every_rank(const ProcessGroup& group, double value, const std::string& what) {
  if (group.size() <= 1) return;
  std::vector<double> all(group.size(), 0.0);
  all[group.rank()] = value;
  group.gather(&all, std::vector<long>(group.size(), 1));
  for (int r = 1; r < group.size(); ++r) {
    if (all[r] != all[0]) {
      throw InputError("rank " + std::to_string(r) + " of " + std::to_string(group.size()) + " has other " + what +
                       " than rank 0 (every rank must read the same files with the same options)");
    }
  }
}

}  // namespace switchdyn
