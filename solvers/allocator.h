#pragma once
// For applications (the CLI, the benchmarks, a host program that fits many models): a
// process-wide allocator setting the library itself never makes.

namespace switchdyn {

// Keeps memory freed by one Ceres solve for the next instead of returning it to the system.
// Every solve allocates its Jacobian, normal equations and factorisation afresh; with glibc's
// defaults blocks over its (adaptive) mmap threshold are unmapped on free and faulted in
// zeroed on the next solve, a large share of a golf-sized fit's system time. Raises glibc's
// mmap threshold to its maximum (32 MiB on 64-bit) and its trim threshold to 1 GiB; returns
// false where the C library has no such setting (then nothing changes).
bool retain_freed_memory();

}  // namespace switchdyn
