#include "solvers/runtime/allocator.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace switchdyn {

bool retain_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kTrimThreshold = 1024 * 1024 * 1024;
  if constexpr (kGlibcAllocator) {
    return mallopt(M_MMAP_MAX, 0) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
  }
#endif
  return false;
}

}  // namespace switchdyn
