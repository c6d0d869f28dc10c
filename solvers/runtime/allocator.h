#pragma once
// For applications (the CLI, the benchmarks, a host program that fits many models): a
// process-wide allocator setting the library itself never makes.

#include <cstdlib>  // defines __GLIBC__ on glibc

namespace switchdyn {

// Whether the process allocates with glibc's malloc: not under AddressSanitizer, whose
// allocator replaces it (GCC defines __SANITIZE_ADDRESS__, clang answers __has_feature).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SWITCHDYN_SANITIZER_ALLOCATOR 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SWITCHDYN_SANITIZER_ALLOCATOR 1
#endif
#if defined(__GLIBC__) && !defined(SWITCHDYN_SANITIZER_ALLOCATOR)
constexpr bool kGlibcAllocator = true;
#else
constexpr bool kGlibcAllocator = false;
#endif

// Keeps memory freed by one Ceres solve for the next instead of returning it to the system.
// Every solve allocates its Jacobian, normal equations and factorisation afresh; with glibc's
// defaults the large blocks are mmap'ed one by one, unmapped on free and faulted in zeroed on
// the next solve, a large share of a golf-sized fit's system time. Turns off glibc's per-block
// mmap (M_MMAP_MAX 0) and raises its trim threshold to 1 GiB; returns whether that took
// effect (false without glibc's allocator, kGlibcAllocator: then nothing changes).
bool retain_freed_memory();

}  // namespace switchdyn
