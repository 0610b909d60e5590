/// @file
/// @brief Transparent huge page advice for large buffers.
#include "nav4d/core/memory.hpp"

#include <array>
#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace nav4d {

void advise_huge_pages(void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (data == nullptr || last <= first) return;
  // Advice only: a refusal (THP disabled, old kernel) leaves ordinary pages, which is correct.
  (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void keep_freed_memory() noexcept {
#if defined(__GLIBC__)
  (void)mallopt(M_MMAP_THRESHOLD, 32 << 20);
  (void)mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // One arena for every thread: kept blocks that one thread freed are then reused by the others
  // instead of each thread's arena holding its own peak.
  (void)mallopt(M_ARENA_MAX, 1);
  // The heap's first kChunks * kChunk bytes advised as transparent huge pages: a fresh 4 KiB page
  // costs about 10 us to fault in on a virtual machine, and a one-shot command (a stereo pair)
  // first-touches tens of MB. The chunks stay below the mmap threshold, so they come from the
  // heap, and once freed they stay in it (trim threshold) for the allocations that follow.
  constexpr std::size_t kChunk = std::size_t{30} << 20;
  constexpr int kChunks = 2;
  std::array<void*, kChunks> chunks{};
  for (auto& c : chunks) {
    c = std::malloc(kChunk);
    if (c != nullptr) advise_huge_pages(c, kChunk);
  }
  for (void* c : chunks) std::free(c);
#endif
}

}  // namespace nav4d
