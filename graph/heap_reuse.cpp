#include "graph/heap_reuse.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace surfdiff {

namespace {
constexpr std::size_t kMmapThreshold = std::size_t(256) << 20;  // blocks below it come from the heap
bool heap_reuse_set = false;
}  // namespace

bool keep_freed_blocks_for_reuse() {
#if defined(__GLIBC__)
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.")) return false;
  // Blocks up to 256 MB come from the heap (not their own mapping), and the heap's free top
  // is returned to the kernel only beyond 1 GB.
  heap_reuse_set = mallopt(M_MMAP_THRESHOLD, int(kMmapThreshold)) == 1 && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return heap_reuse_set;
#else
  return false;
#endif
}

bool heap_on_huge_pages(std::size_t bytes) {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  // Below the mmap threshold the block comes from the heap's top, and freed it stays there (the
  // trim threshold is larger): the address range the next allocations are cut from.
  if (!heap_reuse_set || bytes >= kMmapThreshold) return false;
  void* block = std::malloc(bytes);
  if (!block) return false;
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  const auto start = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t first = (start + huge - 1) & ~(huge - 1), last = (start + bytes) & ~(huge - 1);
  std::free(block);
  return last > first && madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE) == 0;
#else
  (void)bytes;
  return false;
#endif
}

}  // namespace surfdiff
