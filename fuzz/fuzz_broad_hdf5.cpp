/// @file
/// @brief libFuzzer harness: a BROAD trial from an HDF5 file image in memory (io::read_broad on
/// bytes, libhdf5's core driver; the reader silences libhdf5's error stack itself).
#include <span>

#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/recording_io.hpp"

// An allocation beyond what the machine has fails as it does outside ASan (libhdf5 then reports
// an error, nav4d's own allocations throw std::bad_alloc: still a finding) instead of stopping
// the process.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
// libhdf5 1.10.8 (Debian 12) leaks on many error paths of a malformed file; upstream has fixed
// dozens since (HDFGroup/hdf5 issues 2599, 2602, 4586, CVE-2018-11202, ...). The reader frees all
// it is handed: ids are closed on every path, and it reads no variable-length data, which the
// caller would have to reclaim. So a leak inside libhdf5 is libhdf5's; any other stays a finding.
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

NAV4D_FUZZ_TARGET((void)nav4d::io::read_broad(std::as_bytes(std::span(data, size)), "trial.hdf5"))
