// A process-wide malloc setting for programs that run many pairs (the surfdiff command, the
// benchmarks): a pair frees lattice-sized blocks (2-8 MB: densities, masks, the device
// buffers' host memory on a CPU device) that the next pair allocates again. By default glibc
// hands such blocks back to the kernel (munmap, or trimming the heap's top), and the next pair
// pays a page fault and zero-fill per 4 kB touched. Kept in the heap instead, they are reused
// as they are. Measured on TIM 17x17 at 1.0 A (docs/performance.md): 1.07x pairs/s, the same
// peak RSS. Call once at the start of main, before threads start; a library embedding surfdiff
// leaves its host's malloc alone. GLIBC_TUNABLES naming a malloc setting wins (no change).
#pragma once

namespace surfdiff {

// Returns false when left alone (GLIBC_TUNABLES sets malloc tunables, or not glibc).
bool keep_freed_blocks_for_reuse();

}  // namespace surfdiff
