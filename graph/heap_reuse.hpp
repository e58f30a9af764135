// Process-wide malloc settings for programs that run pairs (the surfdiff command, the
// benchmarks): a pair frees lattice-sized blocks (2-8 MB: densities, masks, the device
// buffers' host memory on a CPU device) that the next pair allocates again. By default glibc
// hands such blocks back to the kernel (munmap, or trimming the heap's top), and the next pair
// pays a page fault and zero-fill per 4 kB touched. Kept in the heap instead, they are reused
// as they are. Measured on TIM 17x17 at 1.0 A (docs/performance.md): 1.07x pairs/s, the same
// peak RSS.
//
// A fresh process still faults in every page it touches once: 21k faults for a one-off CALB
// pair (`surfdiff pair`), a third of its wall time on a VM (docs/performance-round-two.md).
// With the heap's first part on transparent huge pages, a fault maps 2 MB: 5.5-5.9k faults,
// wall 0.51 -> 0.40 s (medians). An ensemble gains no speed from it (TIM 17x17 1.004x) and its
// peak RSS grew by 40-100 MB on the XTC matrix, so only the pair command asks for it.
//
// Call keep_freed_blocks_for_reuse once at the start of main, before threads start, and
// heap_on_huge_pages after it, before the heap has grown; a library embedding surfdiff leaves
// its host's malloc alone. GLIBC_TUNABLES naming a malloc setting wins (no change).
#pragma once

#include <cstddef>

namespace surfdiff {

// Returns false when left alone (GLIBC_TUNABLES sets malloc tunables, or not glibc).
bool keep_freed_blocks_for_reuse();

// After keep_freed_blocks_for_reuse: grows the heap by `bytes` of address space (no page is
// touched; the heap keeps its free top) and asks for transparent huge pages there (madvise, which
// /sys/kernel/mm/transparent_hugepage/enabled = madvise, Debian's default, needs). RSS grows only
// as pages are touched, by up to 2 MB more than 4 kB pages would. Returns false when not done (the
// heap reuse not set, or no transparent huge pages in this kernel).
bool heap_on_huge_pages(std::size_t bytes = std::size_t(240) << 20);

}  // namespace surfdiff
