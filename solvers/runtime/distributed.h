#pragma once
// The processes one fit is shared over (`mpirun -np N switchdyn fit`): what the rounds need from
// them, and nothing MPI-specific, so that the library builds and behaves the same without MPI.
// ProcessGroup itself is the one-process group; the MPI one (distributed_mpi.h) is built only
// with SWITCHDYN_MPI and linked by the CLI.

#include <functional>
#include <string>
#include <vector>

namespace switchdyn {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // All-gather in place: rank r's part is counts[r] doubles starting at the sum of
  // counts[0..r); on entry this process's part holds its values, on return every part holds its
  // owner's. The bytes are moved, never combined, so a result built from them is the same on
  // every rank and for every rank count.
  virtual void gather(std::vector<double>* values, const std::vector<long>& counts) const {
    (void)values, (void)counts;
  }
  // Whether `flag` is true on any rank (every rank gets the same answer).
  virtual bool any(bool flag) const { return flag; }
  // Ends every process of the group with `code` after this one has reported why; used where a
  // failure may be this rank's alone, so that no other rank waits for it forever.
  [[noreturn]] virtual void abort(int code) const;
};

// Whether this process was started by an MPI launcher (mpirun, srun) as one of several: read
// from the launcher's environment, so that a build without MPI can tell too.
bool launched_by_mpi();

// Which rank does each piece of work (a sequence's variational solve, a state's generative
// solve), by its cost: the costliest first, each to the rank with the least cost so far (ties
// to the lower rank). Deterministic, so every rank computes the same assignment.
std::vector<int> assign_to_ranks(const std::vector<long>& costs, int ranks);

// Contiguous doubles that a piece of work computes.
struct ValueSpan {
  double* data;
  long size;
};

// After each rank has done its pieces of work (owner[i] == its rank): every piece's values,
// spans_of(i), copied from its owner to every other rank. spans_of must give the same sizes on
// every rank.
void share_by_owner(const ProcessGroup& group, const std::vector<int>& owner,
                    const std::function<std::vector<ValueSpan>(int)>& spans_of);

// An order-sensitive fingerprint of the numbers and text a rank read, for checking that every
// rank fits the same data with the same options (exact in a double: 52 bits).
double fingerprint(const std::vector<const double*>& blocks, const std::vector<long>& sizes, const std::string& text);

// Throws InputError naming the first rank whose fingerprint differs from rank 0's.
void check_same_on_every_rank(const ProcessGroup& group, double value, const std::string& what);

}  // namespace switchdyn
