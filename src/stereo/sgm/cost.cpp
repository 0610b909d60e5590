/// @file
/// @brief The Hamming cost kernels (portable, AVX2 by nibble tables, AVX-512 VPOPCNTQ) and their
/// dispatch.
#include "cost.hpp"

#include "simd.hpp"

namespace nav4d::stereo::detail {

/// rev for the cost rows below: the right row's codes reversed, then `extra` copies of its first
/// column (the border).
NAV4D_INLINE void reverse_row(const std::uint64_t* __restrict cr, int w, int extra, std::uint64_t* __restrict rev) {
  for (int i = 0; i < w; ++i) rev[i] = cr[w - 1 - i];
  for (int i = w; i < w + extra; ++i) rev[i] = cr[0];
}

/// Hamming costs of one row: out[x * dp + d] = popcount(cl[x] ^ cr[x - b[x] - d - dmin]) for d < dp
/// (b = 0 without a band; with the full range dp is the padded range, whose entries d >=
/// num_disparities are never selected). `rev` holds the right row reversed and extended by the
/// padded range of copies of its first column (the border), so that the codes of one pixel's
/// disparities are contiguous: cr[x - b - d - dmin] = rev[w - 1 - x + dmin + b + d].
NAV4D_INLINE void cost_row_body(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp,
                                int dmin, int span, const std::int16_t* __restrict band_base,
                                std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  reverse_row(cr, w, dmin + span, rev);
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const std::uint64_t a = cl[x];
    const int b = band_base != nullptr ? band_base[x] : 0;
    const std::uint64_t* r = rev + (w - 1 - x + dmin + b);
    for (int d = 0; d < dp; ++d) c[d] = static_cast<std::uint8_t>(__builtin_popcountll(a ^ r[d]));
  }
}

NAV4D_CLONES
void cost_row_portable(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin,
                       int span, const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev,
                       std::uint8_t* __restrict out) {
  cost_row_body(cl, cr, w, dp, dmin, span, band_base, rev, out);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define NAV4D_HAVE_VPOPCNT 1
/// cost_row_body with AVX-512's vector popcount (VPOPCNTQ: 8 codes per instruction), run where
/// the CPU has it (Ice Lake, Zen 4 and later; a target_clones entry cannot name that ISA). dp is
/// a multiple of 16 (whole vectors of the volumes).
__attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512vpopcntdq"))) void cost_row_vpopcnt(
    const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin, int span,
    const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  reverse_row(cr, w, dmin + span, rev);
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const __m512i a = _mm512_set1_epi64(static_cast<long long>(cl[x]));
    const int b = band_base != nullptr ? band_base[x] : 0;
    const std::uint64_t* r = rev + (w - 1 - x + dmin + b);
    for (int d = 0; d < dp; d += 16) {
      const __m512i p0 = _mm512_popcnt_epi64(_mm512_xor_si512(a, _mm512_loadu_si512(r + d)));
      const __m512i p1 = _mm512_popcnt_epi64(_mm512_xor_si512(a, _mm512_loadu_si512(r + d + 8)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(c + d),
                       _mm_unpacklo_epi64(_mm512_maskz_cvtepi64_epi8(0xFF, p0), _mm512_maskz_cvtepi64_epi8(0xFF, p1)));
    }
  }
}

/// The bits of each 64-bit lane of v, counted by nibbles through `table` (VPSHUFB) and summed
/// by VPSADBW.
__attribute__((target("avx2"), always_inline)) inline __m256i bit_counts64(__m256i v, __m256i table, __m256i nibble,
                                                                           __m256i zero) {
  const __m256i lo = _mm256_and_si256(v, nibble);
  const __m256i hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), nibble);
  return _mm256_sad_epu8(_mm256_add_epi8(_mm256_shuffle_epi8(table, lo), _mm256_shuffle_epi8(table, hi)), zero);
}

/// cost_row_body with AVX2 (no vector popcount): the codes' bits counted by nibbles through a
/// 16-entry table (VPSHUFB), the 8 byte counts of a code summed by VPSADBW; 16 entries per step,
/// reordered into one 16-byte store. dp is a multiple of 16.
__attribute__((target("avx2"))) void cost_row_avx2(const std::uint64_t* __restrict cl,
                                                   const std::uint64_t* __restrict cr, int w, int dp, int dmin,
                                                   int span, const std::int16_t* __restrict band_base,
                                                   std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  reverse_row(cr, w, dmin + span, rev);
  const __m256i table =
      _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i nibble = _mm256_set1_epi8(0x0F);
  const __m256i zero = _mm256_setzero_si256();
  // After the sums, 64-bit lane i of the combined vector holds in its low word the counts of
  // entries i, 4 + i, 8 + i, 12 + i (one byte each); the low words of the four lanes, then
  // bytes 4 i + k to k * 4 + i, give the entries in order.
  const __m256i words = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
  const __m128i order = _mm_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const __m256i a = _mm256_set1_epi64x(static_cast<long long>(cl[x]));
    const int b = band_base != nullptr ? band_base[x] : 0;
    const std::uint64_t* r = rev + (w - 1 - x + dmin + b);
    for (int d = 0; d < dp; d += 16) {
      __m256i n[4];  // entries d + 4 q .. d + 4 q + 3
      for (std::size_t q = 0; q < 4; ++q) {
        const __m256i codes = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + d + 4 * static_cast<int>(q)));
        n[q] = bit_counts64(_mm256_xor_si256(a, codes), table, nibble, zero);
      }
      const __m256i t = _mm256_or_si256(_mm256_or_si256(n[0], _mm256_slli_epi64(n[1], 8)),
                                        _mm256_or_si256(_mm256_slli_epi64(n[2], 16), _mm256_slli_epi64(n[3], 24)));
      const __m128i low = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(t, words));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(c + d), _mm_shuffle_epi8(low, order));
    }
  }
}
#endif

bool hamming_kernel_runs(HammingKernel k) {
  switch (k) {
#if defined(NAV4D_HAVE_VPOPCNT)
    case HammingKernel::kVpopcnt:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512vpopcntdq") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
    case HammingKernel::kAvx2: return __builtin_cpu_supports("avx2");
#endif
    case HammingKernel::kPortable: return true;
    default: return false;
  }
}

HammingKernel hamming_kernel() {
  static const HammingKernel k = [] {
    if (std::getenv("NAV4D_NO_AVX2") != nullptr || !hamming_kernel_runs(HammingKernel::kAvx2)) {
      return HammingKernel::kPortable;
    }
    if (std::getenv("NAV4D_NO_AVX512") == nullptr && hamming_kernel_runs(HammingKernel::kVpopcnt)) {
      return HammingKernel::kVpopcnt;
    }
    return HammingKernel::kAvx2;
  }();
  return k;
}

/// cost_row_body by the CPU's kernel. dp is a multiple of 16 (whole vectors of the volumes), as
/// the vector kernels need.
void cost_row(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin, int span,
              const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  cost_row(hamming_kernel(), cl, cr, w, dp, dmin, span, band_base, rev, out);
}

void cost_row(HammingKernel k, const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp,
              int dmin, int span, const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev,
              std::uint8_t* __restrict out) {
  switch (k) {
#if defined(NAV4D_HAVE_VPOPCNT)
    case HammingKernel::kVpopcnt: cost_row_vpopcnt(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
    case HammingKernel::kAvx2: cost_row_avx2(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
#endif
    default: cost_row_portable(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
  }
}

}  // namespace nav4d::stereo::detail
