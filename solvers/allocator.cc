#include "solvers/allocator.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace switchdyn {

bool retain_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kTrimThreshold = 1024 * 1024 * 1024;
  // No block is mmap'ed on its own (M_MMAP_MAX 0): every block comes from the heap, where
  // the trim threshold keeps it after free.
  return mallopt(M_MMAP_MAX, 0) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
#else
  return false;
#endif
}

}  // namespace switchdyn
