#pragma once
// The processes one fit is shared over (`mpirun -np N switchdyn fit`): what the rounds need from
// them, and nothing MPI-specific, so that the library builds and behaves the same without MPI.
// ProcessGroup itself is the one-process group; the MPI one (distributed_mpi.h) is built only
// with SWITCHDYN_MPI and linked by the CLI.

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

// Which rank solves each sequence's variational problem: by frames, the longest sequences first,
// each to the rank with the fewest frames so far (ties to the lower rank). Deterministic, so
// every rank computes the same assignment.
std::vector<int> assign_sequences(const std::vector<long>& frames, int ranks);

// An order-sensitive fingerprint of the numbers and text a rank read, for checking that every
// rank fits the same data with the same options (exact in a double: 52 bits).
double fingerprint(const std::vector<const double*>& blocks, const std::vector<long>& sizes, const std::string& text);

// Throws InputError naming the first rank whose fingerprint differs from rank 0's.
void check_same_on_every_rank(const ProcessGroup& group, double value, const std::string& what);

}  // namespace switchdyn
