/// @file
/// @brief Large output buffers: reserve them so that filling them costs few page faults.
#pragma once

#include <cstddef>
#include <vector>

namespace nav4d {

/// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with transparent huge
/// pages (Linux madvise(MADV_HUGEPAGE)); a no-op on other systems, for small ranges, or when the
/// kernel refuses. Only pages not yet touched benefit.
void advise_huge_pages(void* data, std::size_t bytes) noexcept;

/// Keeps freed large blocks in the process for reuse instead of returning them to the kernel
/// (glibc: mmap threshold 32 MiB, trim threshold 1 GiB, one malloc arena for all threads; a
/// no-op elsewhere). For programs that allocate and free the same large images every frame: each
/// fresh allocation would be paid again in page faults (measured in docs/benchmarks.md). The
/// resident size stays at its peak, one peak for the process rather than one per thread's arena
/// (the one-hour built-in run with its perception beside the positioning: 350 -> 285 MB). The
/// heap's first 60 MiB are also advised as transparent huge pages (Linux): a one-shot command
/// first-touches tens of MB of fresh heap, and on a virtual machine each 4 KiB page costs about
/// 10 us to fault in (a cold `nav4d stereo` on a MiddEval3-Q pair: 6 200 -> 2 100 faults, matcher
/// 24 -> 15 ms; the one-hour run's peak about 13 MB higher). Call once at program start; nav4d's
/// command-line tool and benchmarks do.
void keep_freed_memory() noexcept;

/// v.reserve(n) for a vector about to be filled once with n elements (a trajectory of a long
/// recording): a fresh allocation advised as huge pages, so that filling 100 MB costs tens of page
/// faults instead of tens of thousands (which dominate on virtual machines).
template <class T>
void reserve_large(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  advise_huge_pages(v.data() + v.size(), (n - v.size()) * sizeof(T));
}

}  // namespace nav4d
