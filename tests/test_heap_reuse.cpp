// graph/heap_reuse: lattice-sized blocks come from the heap (kept there when freed, not mapped
// and unmapped one by one), and the heap's first part is advised for transparent huge pages.
// Each test runs in its own process (gtest_discover_tests), so the settings stay in their test.
// The tests read glibc's own view (mallinfo2) and the kernel's (/proc/self/smaps).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "graph/heap_reuse.hpp"

namespace {

constexpr std::size_t kLattice = 6u << 20;  // about a CALB pair lattice's float field

// The VmFlags of the mapping of /proc/self/smaps that holds a block's middle ("" when none
// does): the advice begins at the first 2 MB boundary of the heap's free top, so a block's
// first bytes may lie before it.
std::string flags_of_mapping_holding(const void* block, std::size_t size) {
  const auto at = reinterpret_cast<std::uintptr_t>(block) + size / 2;
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream range(line);
    if (range >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= at && at < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line;
    }
  }
  return "";
}

}  // namespace

#if defined(__GLIBC__)

TEST(HeapReuse, ALatticeSizedBlockComesFromTheHeap) {
  if (!surfdiff::keep_freed_blocks_for_reuse()) GTEST_SKIP() << "malloc left alone here (GLIBC_TUNABLES, or a sanitizer's malloc)";
  void* block = std::malloc(kLattice);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kLattice);
  // glibc's own threshold (128 kB) would give it a mapping of its own, unmapped again on free.
  EXPECT_LT(mallinfo2().hblkhd, kLattice) << "the block was mapped on its own";
  std::free(block);
}

TEST(HeapReuse, TheHeapsFirstPartIsAdvisedForHugePages) {
  if (!surfdiff::keep_freed_blocks_for_reuse()) GTEST_SKIP() << "malloc left alone here (GLIBC_TUNABLES, or a sanitizer's malloc)";
  // Blocks larger than any the heap has freed so far, so that they come from its top (a
  // freed block below it, kept there by small blocks the smaps reading leaves, would serve a
  // block of its size again, unadvised: heap_on_huge_pages is for the start of main).
  constexpr std::size_t before_size = 32u << 20, after_size = 64u << 20;
  void* before = std::malloc(before_size);
  ASSERT_NE(before, nullptr);
  EXPECT_EQ(flags_of_mapping_holding(before, before_size).find(" hg"), std::string::npos)
      << "advised before heap_on_huge_pages: " << flags_of_mapping_holding(before, before_size);
  std::free(before);
  if (!surfdiff::heap_on_huge_pages()) GTEST_SKIP() << "no transparent huge pages in this kernel";
  void* block = std::malloc(after_size);
  ASSERT_NE(block, nullptr);
  // "hg" is the kernel's VmFlags mnemonic for MADV_HUGEPAGE.
  const std::string flags = flags_of_mapping_holding(block, after_size);
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
  std::free(block);
}

#endif
