/// @file
/// @brief Hamming matching costs of census codes, row by row, by the CPU's kernel (private to
/// stereo).
#pragma once
#include <cstdint>

namespace nav4d::stereo::detail {

/// The Hamming kernel of this CPU, chosen once: VPOPCNTQ where it has AVX-512's vector popcount,
/// else AVX2, else the portable one. NAV4D_NO_AVX512 (set, any value) keeps to the AVX2 and
/// portable kernels, NAV4D_NO_AVX2 to the portable one: for comparisons, and for testing those
/// on a CPU that has the wider ones.
enum class HammingKernel { kPortable, kAvx2, kVpopcnt };
HammingKernel hamming_kernel();
/// Whether this CPU (and build) runs kernel k, whatever the environment says: the portable one
/// everywhere.
bool hamming_kernel_runs(HammingKernel k);

/// Hamming costs of one row (cost_row_body, cost.cpp) by the CPU's kernel. dp is a multiple of 16
/// (whole vectors of the volumes), as the vector kernels need.
void cost_row(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin, int span,
              const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev, std::uint8_t* __restrict out);
/// cost_row by kernel k, which this CPU must run (hamming_kernel_runs): for the stage tests.
void cost_row(HammingKernel k, const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp,
              int dmin, int span, const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev,
              std::uint8_t* __restrict out);

}  // namespace nav4d::stereo::detail
