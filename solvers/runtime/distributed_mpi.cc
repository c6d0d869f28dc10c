#include "solvers/runtime/distributed_mpi.h"

#include <mpi.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace switchdyn {
namespace {

class MpiGroup : public ProcessGroup {
 public:
  MpiGroup() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiGroup() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void gather(std::vector<double>* values, const std::vector<long>& counts) const override {
    std::vector<int> sizes(size_), offsets(size_);
    long at = 0;
    for (int r = 0; r < size_; ++r) {
      // MPI counts are ints: 2^31 doubles (16 GiB) per rank and per call at most.
      if (counts[r] > INT_MAX || at > INT_MAX) {
        throw std::runtime_error("MPI gather of " + std::to_string(counts[r]) + " values from rank " + std::to_string(r) +
                                 " exceeds MPI's int counts");
      }
      sizes[r] = static_cast<int>(counts[r]);
      offsets[r] = static_cast<int>(at);
      at += counts[r];
    }
    if (static_cast<long>(values->size()) != at) throw std::logic_error("MPI gather: buffer size differs from the counts");
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, values->data(), sizes.data(), offsets.data(), MPI_DOUBLE,
                   MPI_COMM_WORLD);
  }

  bool any(bool flag) const override {
    int mine = flag ? 1 : 0, out = 0;
    MPI_Allreduce(&mine, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out != 0;
  }

  [[noreturn]] void abort(int code) const override {
    std::fflush(stdout);
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest if it did
  }

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace

std::unique_ptr<ProcessGroup> start_mpi(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  return std::make_unique<MpiGroup>();
}

}  // namespace switchdyn
