#include "solvers/runtime/distributed.h"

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

std::vector<int> assign_sequences(const std::vector<long>& frames, int ranks) {
  std::vector<int> owner(frames.size(), 0);
  std::vector<long> load(ranks, 0);
  for (int n : biggest_first(frames)) {
    int best = 0;
    for (int r = 1; r < ranks; ++r) {
      if (load[r] < load[best]) best = r;
    }
    owner[n] = best;
    load[best] += frames[n];
  }
  return owner;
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
