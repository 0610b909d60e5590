/// @file
/// @brief Semi-global matching (Hirschmüller 2008) on census costs (Zabih & Woodfill 1994).
#include "nav4d/stereo/sgm_matcher.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <span>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif
#include <opencv2/imgproc.hpp>
#include <utility>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/parallel.hpp"

namespace nav4d::stereo {
namespace {

constexpr std::uint16_t kPad = 0x3FFF;  // sentinel beyond the disparity range
constexpr int kCensusW = 9;
constexpr int kCensusH = 7;

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__)
#define NAV4D_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define NAV4D_CLONES
#endif
// Kernels inlined into the cloned stage functions, so that each clone vectorises them for its ISA.
#if defined(__GNUC__)
#define NAV4D_INLINE inline __attribute__((always_inline))
#define NAV4D_LAMBDA_INLINE __attribute__((always_inline))
#else
#define NAV4D_INLINE inline
#define NAV4D_LAMBDA_INLINE
#endif

constexpr int kLanes = 16;  // disparities per vector step (16 x uint16 = one AVX2 register)
/// The widest band the register kernels take, in vectors (80 disparities: the coarse level of
/// a 160-disparity range); wider bands take the general sweep.
constexpr int kBandVectors = 5;

/// Disparity slots per pixel in the volumes: num_disparities rounded up to whole vectors.
int padded_disparities(int dn) { return (dn + kLanes - 1) / kLanes * kLanes; }

// Portable vectors (GCC/Clang vector extensions): each target clone compiles them for its ISA
// (AVX2 in the x86-64-v3 clone, SSE2 pairs in the default one). The helpers taking and returning
// them are always inlined file-local functions, so the psABI note about passing 32-byte vectors
// without AVX does not apply to any call that is emitted.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif
using V16 = std::uint16_t __attribute__((vector_size(32)));
using V16b = std::uint8_t __attribute__((vector_size(16)));
using V32b = std::uint8_t __attribute__((vector_size(32)));
using V8h = std::uint16_t __attribute__((vector_size(16)));
using V4w = std::uint32_t __attribute__((vector_size(16)));
using V8i = std::int32_t __attribute__((vector_size(32)));
using V8f = float __attribute__((vector_size(32)));

NAV4D_INLINE V16 load16(const std::uint16_t* p) {
  V16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
NAV4D_INLINE V16 load_cost16(const std::uint8_t* p) {
  V16b v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, V16);
}
NAV4D_INLINE void store16(std::uint16_t* p, V16 v) { std::memcpy(p, &v, sizeof v); }
/// store16 past the caches (non-temporal, 16-byte aligned p) where SSE2 has it: the sum volumes
/// are written once and read once, and a cached store first reads the line it fills. Ordered
/// before other threads' reads by stream_fence().
NAV4D_INLINE void stream16(std::uint16_t* p, V16 v) {
#if defined(__SSE2__)
  __m128i lo, hi;
  std::memcpy(&lo, &v, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&v) + sizeof lo, sizeof hi);
  _mm_stream_si128(reinterpret_cast<__m128i*>(p), lo);
  _mm_stream_si128(reinterpret_cast<__m128i*>(p + 8), hi);
#else
  store16(p, v);
#endif
}
NAV4D_INLINE void stream_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}
NAV4D_INLINE V16 vmin(V16 a, V16 b) { return a < b ? a : b; }
NAV4D_INLINE V16 vmax(V16 a, V16 b) { return a > b ? a : b; }
// Every lane from one scalar. A macro, not a function: a helper's vector code is lowered for the
// default ISA before it is inlined into a clone (there a broadcast became 8 to 16 inserts); the
// expression written in the clone's own body is one broadcast.
#define NAV4D_SPLAT(x) (V16{} + static_cast<std::uint16_t>(x))
/// The minimum of the lanes, in every lane (a butterfly: each step pairs lanes i and i ^ 8, 4, 2, 1).
NAV4D_INLINE V16 hmin_all(V16 v) {
  v = vmin(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  v = vmin(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11));
  v = vmin(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13));
  return vmin(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
}
NAV4D_INLINE std::uint16_t hmin(V16 v) { return hmin_all(v)[0]; }
/// The minima of 16 vectors at once: lane i of the result is the minimum of in[i]'s lanes (a
/// transposed reduction: four stages, each pairing two vectors and halving the lanes that one
/// vector's partial minima occupy; about 3 instructions per vector instead of a butterfly's 8
/// and an extraction).
NAV4D_INLINE V16 hmin16(const std::array<V16, 16>& in) {
  std::array<V16, 8> a{};
  for (std::size_t i = 0; i < 8; ++i) {  // lanes 0-7: in[i], 8-15: in[8 + i]
    const V16 p = in[i], q = in[8 + i];
    a[i] = vmin(__builtin_shufflevector(p, q, 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23),
                __builtin_shufflevector(p, q, 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31));
  }
  std::array<V16, 4> b{};
  for (std::size_t i = 0; i < 4; ++i) {  // groups of 4 lanes
    const V16 p = a[2 * i], q = a[2 * i + 1];
    b[i] = vmin(__builtin_shufflevector(p, q, 0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27),
                __builtin_shufflevector(p, q, 4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31));
  }
  std::array<V16, 2> c{};
  for (std::size_t i = 0; i < 2; ++i) {  // groups of 2 lanes
    const V16 p = b[2 * i], q = b[2 * i + 1];
    c[i] = vmin(__builtin_shufflevector(p, q, 0, 1, 4, 5, 16, 17, 20, 21, 8, 9, 12, 13, 24, 25, 28, 29),
                __builtin_shufflevector(p, q, 2, 3, 6, 7, 18, 19, 22, 23, 10, 11, 14, 15, 26, 27, 30, 31));
  }
  return vmin(__builtin_shufflevector(c[0], c[1], 0, 2, 4, 6, 16, 18, 20, 22, 8, 10, 12, 14, 24, 26, 28, 30),
              __builtin_shufflevector(c[0], c[1], 1, 3, 5, 7, 17, 19, 21, 23, 9, 11, 13, 15, 25, 27, 29, 31));
}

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

/// The Hamming kernel of this CPU, chosen once: VPOPCNTQ where it has AVX-512's vector popcount,
/// else AVX2, else the portable one. NAV4D_NO_AVX512 (set, any value) keeps to the AVX2 and
/// portable kernels, NAV4D_NO_AVX2 to the portable one: for comparisons, and for testing those
/// on a CPU that has the wider ones.
enum class HammingKernel { kPortable, kAvx2, kVpopcnt };
HammingKernel hamming_kernel() {
#if defined(NAV4D_HAVE_VPOPCNT)
  static const HammingKernel k = [] {
    if (std::getenv("NAV4D_NO_AVX2") != nullptr || !__builtin_cpu_supports("avx2")) return HammingKernel::kPortable;
    if (std::getenv("NAV4D_NO_AVX512") == nullptr && __builtin_cpu_supports("avx512vpopcntdq") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw")) {
      return HammingKernel::kVpopcnt;
    }
    return HammingKernel::kAvx2;
  }();
  return k;
#else
  return HammingKernel::kPortable;
#endif
}

/// cost_row_body by the CPU's kernel. dp is a multiple of 16 (whole vectors of the volumes), as
/// the vector kernels need.
void cost_row(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin, int span,
              const std::int16_t* __restrict band_base, std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  switch (hamming_kernel()) {
#if defined(NAV4D_HAVE_VPOPCNT)
    case HammingKernel::kVpopcnt: cost_row_vpopcnt(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
    case HammingKernel::kAvx2: cost_row_avx2(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
#endif
    default: cost_row_portable(cl, cr, w, dp, dmin, span, band_base, rev, out); return;
  }
}

/// Winner takes all on one row: the sum of both sweeps' costs, the left disparities with subpixel
/// parabola and the uniqueness test, and the left-right check (invalid = inf). Pixels are dp
/// entries apart; entry k of pixel x is disparity index b[x] + k (b = 0 without a band), of which
/// the first `lanes` are real. The right view's winners (right pixel xr sees left pixel
/// xr + d + dmin):
///  - search: the minimum over the disparities searched for every right pixel, as in
///    Hirschmüller's paper;
///  - from the left: right pixel xr keeps the disparity of the cheapest left pixel whose winner
///    lands on it, as OpenCV's StereoSGBM does (cheaper, more permissive).
/// With a band and `reject_edges`, a winner on an edge of its band that is not an end of the
/// range [0, range) is invalid; with `reject_ends`, one on the last index of the range, or on the
/// first when dmin > 0. `max_total` bounds the summed costs.
struct SelectParams {
  int w = 0;
  int lanes = 0;  ///< real entries per pixel
  int dp = 0;     ///< entries per pixel
  int span = 0;   ///< the padded full range
  int range = 0;  ///< disparities of the level
  int dmin = 0;
  int max_total = 0;
  bool reject_edges = false;
  bool reject_ends = false;
  int uniqueness = 0;
  int lr_max_diff = 0;
  bool right_search = false;
};

/// One thread's scratch for select_row: per pixel of the row the winner's index (-1: invalid)
/// and the subpixel parabola's numerator and denominator (0: none); the
/// right view's costs and winners with w + 2 span + dmin + 16 entries (entry xr at
/// xr + span + dmin + 16, so that the blocks of the search, and the 16 entries below the sliding
/// window's, stay inside).
struct SelectScratch {
  std::vector<int> best, num, den;
  std::vector<std::uint16_t> cost_r, disp_r;
  explicit SelectScratch(const SelectParams& p) {
    const auto n = static_cast<std::size_t>(p.w);
    best.resize(n);
    num.resize(n);
    den.resize(n);
    cost_r.resize(static_cast<std::size_t>(p.w + 2 * p.span + p.dmin + kLanes));
    disp_r.resize(cost_r.size());
  }
};

NAV4D_CLONES
void select_row(const SelectParams& p, const std::uint16_t* __restrict sa, const std::uint16_t* __restrict sb,
                const std::int16_t* __restrict band_base, float* __restrict dl, SelectScratch& scratch) {
  const float inf = std::numeric_limits<float>::infinity();
  const int w = p.w, lanes = p.lanes, dp = p.dp, span = p.span, range = p.range, dmin = p.dmin;
  const int uniqueness = p.uniqueness;
  const bool right_search = p.right_search;
  int* __restrict best = scratch.best.data();
  int* __restrict num = scratch.num.data();
  int* __restrict den_of = scratch.den.data();
  std::uint16_t* __restrict cost_r = scratch.cost_r.data();
  std::uint16_t* __restrict disp_r = scratch.disp_r.data();
  const int chunks = dp / kLanes;
  const int off = span + dmin + kLanes;
  {  // none (whole vectors: a loop of scalar stores became a slow `rep stos`)
    const int n = w + 2 * span + dmin + kLanes;
    const V16 none = NAV4D_SPLAT(0xFFFF);
    int i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      store16(cost_r + i, none);
      store16(disp_r + i, none);
    }
    for (; i < n; ++i) cost_r[i] = disp_r[i] = 0xFFFF;
  }
  V16 lane{};  // 0, 1, ..., 15
  V16 pad{};   // 0xFFFF in the lanes of the last vector beyond the disparity range
  for (int l = 0; l < kLanes; ++l) {
    lane[l] = static_cast<std::uint16_t>(l);
    if ((chunks - 1) * kLanes + l >= lanes) pad[l] = 0xFFFF;
  }
  const V16 rev_lane = __builtin_shufflevector(lane, lane, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const bool keyed = chunks == 1 && p.max_total < (1 << 12) - 1;  // keys below those of the 0xFFFF pads
  // The right view's entries [at, at + 16) take the costs c (disparities dv) that are lower than
  // theirs: strict, so that the entries from pixels to the left (smaller d) keep ties.
  const auto merge_right = [&](int at, V16 c, V16 dv) NAV4D_LAMBDA_INLINE {
    std::uint16_t* rc = cost_r + at;
    std::uint16_t* rd = disp_r + at;
    const V16 rcv = load16(rc);
    const V16 better = c < rcv;
    store16(rc, vmin(rcv, c));
    store16(rd, better ? dv : load16(rd));
  };
  // Lanes d0 + l of pixel x go to right pixels x - dmin - d0 - l: a reversed block of 16 entries.
  const auto reversed = [](V16 t) NAV4D_LAMBDA_INLINE {
    return __builtin_shufflevector(t, t, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  };
  const auto search_right = [&](int x, int d0, V16 t) NAV4D_LAMBDA_INLINE {
    merge_right(off + x - dmin - d0 - (kLanes - 1), reversed(t),
                rev_lane + NAV4D_SPLAT(static_cast<std::uint16_t>(d0)));
  };
  // The step of the left-to-right view (RightView::kFromLeft): the cheapest left winner landing
  // on a right pixel gives it its disparity.
  const auto from_left = [&](int x, int d, std::uint16_t mn) NAV4D_LAMBDA_INLINE {
    const int xr = x - d - dmin;
    if (xr >= 0 && mn < cost_r[off + xr]) {
      cost_r[off + xr] = mn;
      disp_r[off + xr] = static_cast<std::uint16_t>(d);
    }
  };
  int x0 = 0;  // the pixels before x0 are done
  if (keyed && uniqueness == 0) {
    // 16 pixels at a time: their minima and first winners by one transposed reduction (hmin16)
    // of their keys, the tests on the winners as vectors of the 16 pixels; the results of the
    // pixel loop below, with fewer instructions per pixel.
    alignas(32) std::uint16_t tb[kLanes * kLanes];  // the 16 pixels' totals
    alignas(32) std::uint16_t mn_of[kLanes], d_of[kLanes], k_of[kLanes], bad_of[kLanes], inner_of[kLanes];
    const V16 last = NAV4D_SPLAT(lanes - 1), zero = NAV4D_SPLAT(0), none = NAV4D_SPLAT(0xFFFF);
    const bool edges = band_base != nullptr && p.reject_edges;
    // The right view by a sliding window instead of a read-modify-write of 16 entries per pixel
    // (each overlapping the previous pixel's by 15, so that its load waited for that store): while
    // the bases stay equal, pixel x + 1's reversed block is pixel x's moved up by one entry. `win`
    // (costs) and `win_d` (disparities) hold the entries [ws, ws + 16) of the run of pixels so far,
    // `low` and `low_d` the 16 below, [ws - 16, ws), filled one entry per pixel as the window
    // moves and written out when full; where a base changes, both are written out (the entries
    // before in cost_r, from pixels to the left, keep ties: strict comparisons throughout).
    V16 win = none, win_d = zero, low = none, low_d = zero;
    int ws = -1, moved = 0;  // ws < 0: no run yet
    const auto flush = [&]() NAV4D_LAMBDA_INLINE {
      if (ws < 0) return;
      merge_right(ws - kLanes, low, low_d);
      merge_right(ws, win, win_d);
    };
    const auto add_right = [&](int x, int d0, V16 t) NAV4D_LAMBDA_INLINE {
      const int at = off + x - dmin - d0 - (kLanes - 1);
      const V16 tr = reversed(t);
      const V16 dv = rev_lane + NAV4D_SPLAT(static_cast<std::uint16_t>(d0));
      if (at == ws + 1) {
        low = __builtin_shufflevector(low, win, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
        low_d = __builtin_shufflevector(low_d, win_d, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
        win = __builtin_shufflevector(win, none, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
        win_d = __builtin_shufflevector(win_d, zero, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
        ws = at;
        if (++moved == kLanes) {
          merge_right(ws - kLanes, low, low_d);
          low = none;
          moved = 0;
        }
        const V16 better = tr < win;  // strict: the pixels before (smaller d) keep ties
        win = vmin(win, tr);
        win_d = better ? dv : win_d;
      } else {
        flush();
        ws = at;
        win = tr;
        win_d = dv;
        low = none;
        moved = 0;
      }
    };
    // The 16 pixels from x.
    const auto block = [&](int x) NAV4D_LAMBDA_INLINE {
      V16 b0v = zero;
      if (band_base != nullptr) std::memcpy(&b0v, band_base + x, sizeof b0v);  // bases are >= 0
      std::array<V16, kLanes> keys{};
      for (int i = 0; i < kLanes; ++i) {
        const std::size_t o = static_cast<std::size_t>(x + i) * static_cast<std::size_t>(dp);
        const V16 t = vmax(load16(sa + o) + load16(sb + o), pad);
        store16(tb + i * kLanes, t);
        keys[static_cast<std::size_t>(i)] = (t << 4) | lane;
        if (right_search) add_right(x + i, b0v[i], t);
      }
      const V16 key = hmin16(keys);
      const V16 mn = key >> 4, k = key & NAV4D_SPLAT(15), d = b0v + k;
      V16 bad = zero;
      if (edges) {
        bad |= ((k == zero) & (b0v > zero)) | ((k == last) & (b0v + NAV4D_SPLAT(lanes) < NAV4D_SPLAT(range)));
      }
      if (p.reject_ends) {
        bad |= d == NAV4D_SPLAT(range - 1);
        if (dmin > 0) bad |= d == zero;
      }
      const V16 inner = (k > zero) & (k < last);
      store16(mn_of, mn);
      store16(d_of, d);
      store16(k_of, k);
      store16(bad_of, bad);
      store16(inner_of, inner);
      for (int i = 0; i < kLanes; ++i) {
        const int ki = k_of[i], m = mn_of[i];
        const bool in = inner_of[i] != 0, ok = bad_of[i] == 0;
        const int lo = tb[i * kLanes + (in ? ki - 1 : ki)];
        const int hi = tb[i * kLanes + (in ? ki + 1 : ki)];
        num[x + i] = lo - hi;
        den_of[x + i] = in ? lo - 2 * m + hi : 0;
        best[x + i] = ok ? d_of[i] : -1;
        if (!right_search && ok) from_left(x + i, d_of[i], static_cast<std::uint16_t>(m));
      }
    };
    for (; x0 + kLanes <= w; x0 += kLanes) block(x0);
    // The row's last pixels: a block ending at the row's end, overlapping the one before. Its
    // pixels done twice give the same results again, and their right-view entries, merged
    // again with strict comparisons, change nothing.
    if (x0 < w && w >= kLanes) {
      block(w - kLanes);
      x0 = w;
    }
    flush();  // the last run's entries, before the pixels below and the check read them
  }
  for (int x = x0; x < w; ++x) {
    const std::size_t o = static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const std::uint16_t* a = sa + o;
    const std::uint16_t* b = sb + o;
    const int b0 = band_base != nullptr ? band_base[x] : 0;
    const auto total = [&](int k) { return static_cast<std::uint16_t>(a[k] + b[k]); };
    V16 mv = NAV4D_SPLAT(0xFFFF);
    V16 at = NAV4D_SPLAT(0);  // per lane, the first entry holding that lane's minimum so far
    for (int j = 0; j < chunks; ++j) {
      const std::size_t jo = static_cast<std::size_t>(j * kLanes);
      V16 t = load16(a + jo) + load16(b + jo);
      if (j == chunks - 1) t = vmax(t, pad);
      if (!keyed) at = t < mv ? lane + NAV4D_SPLAT(static_cast<std::uint16_t>(j * kLanes)) : at;  // strict: the first
      mv = vmin(mv, t);
      if (right_search) search_right(x, b0 + j * kLanes, t);
    }
    std::uint16_t mn = 0;
    int k = 0;
    if (keyed) {
      // One vector: the minimum of (cost << 4 | lane) gives the cost and its first lane at once.
      const std::uint16_t key = hmin((mv << 4) | lane);
      mn = static_cast<std::uint16_t>(key >> 4);
      k = key & 15;
    } else {
      // The first entry holding the minimum: the smallest of the lanes' first entries among the
      // lanes whose minimum it is.
      const V16 all = hmin_all(mv);
      mn = all[0];
      k = hmin(mv == all ? at : NAV4D_SPLAT(0xFFFF));
    }
    // Branch-free from here (the tests below flip from pixel to pixel, and mispredicted branches
    // cost more than the work they skip).
    // A winner on an edge of its band that is not an end of the range: the minimum may lie
    // beyond the band.
    const bool edge =
        band_base != nullptr && p.reject_edges && ((k == 0 && b0 > 0) | (k == lanes - 1 && b0 + lanes < range));
    // A winner at the largest disparity searched (or the smallest above 0): the point may be
    // nearer (farther) than the range reaches.
    const bool end = p.reject_ends && ((b0 + k == range - 1) | (dmin > 0 && b0 + k == 0));
    bool ok = !(edge | end);
    if (uniqueness > 0) {
      std::uint16_t second = 0xFFFF;
      for (int i = 0; i < k - 1; ++i) second = std::min(second, total(i));
      for (int i = k + 2; i < lanes; ++i) second = std::min(second, total(i));
      ok = ok && static_cast<int>(second) * 100 >= static_cast<int>(mn) * (100 + uniqueness);
    }
    // Subpixel parabola through the neighbours (none at an end of the band), in the pass below.
    const bool inner = (k > 0) & (k < lanes - 1);
    const int lo = total(inner ? k - 1 : k);
    const int hi = total(inner ? k + 1 : k);
    const int den = lo - 2 * static_cast<int>(mn) + hi;
    const int d = b0 + k;
    num[x] = lo - hi;
    den_of[x] = inner ? den : 0;
    best[x] = ok ? d : -1;
    if (!right_search && ok) from_left(x, d, mn);
  }
  // The subpixel offsets and the left-right check of the whole row at once, 8 pixels per vector
  // (the compiler left the scalar loops unvectorised, and branched on the check's outcome), then
  // the rest: the same operations, the same results. The check reads the right view's disparity
  // at xr = x - best - dmin; entry off + xr lies inside disp_r for every best in [-1, range).
  const int lr_max_diff = p.lr_max_diff;
  const bool lr = lr_max_diff >= 0;
  const V8i iota8 = {0, 1, 2, 3, 4, 5, 6, 7};
  int x8 = 0;
  for (; x8 + 8 <= w; x8 += 8) {
    V8i den, nm, bx;
    std::memcpy(&den, den_of + x8, sizeof den);
    std::memcpy(&nm, num + x8, sizeof nm);
    std::memcpy(&bx, best + x8, sizeof bx);
    const V8i has = den > 0;
    V8f q = 0.5f * __builtin_convertvector(nm, V8f) / __builtin_convertvector(has ? den : V8i{} + 1, V8f);
    q = q > -0.5f ? q : V8f{} - 0.5f;  // std::max(q, -0.5f)
    q = 0.5f < q ? V8f{} + 0.5f : q;   // std::min(q, 0.5f)
    const V8f sub = has ? q : V8f{};
    V8i ok = bx >= 0;
    if (lr) {
      const V8i xr = (iota8 + (x8 - dmin)) - bx;
      V8i dr;
      for (int l = 0; l < 8; ++l) dr[l] = disp_r[off + xr[l]];
      const V8i diff = dr - bx;
      ok &= (xr >= 0) & (dr != 0xFFFF) & ((diff < 0 ? -diff : diff) <= lr_max_diff);
    }
    const V8f d = ok != 0 ? __builtin_convertvector(bx + dmin, V8f) + sub : V8f{} + inf;
    std::memcpy(dl + x8, &d, sizeof d);
  }
  for (int x = x8; x < w; ++x) {
    const int den = den_of[x];
    const float q =
        std::min(std::max(0.5f * static_cast<float>(num[x]) / static_cast<float>(den > 0 ? den : 1), -0.5f), 0.5f);
    const float sub = den > 0 ? q : 0.0f;
    const int bx = best[x];
    const int xr = x - bx - dmin;
    const int dr = disp_r[off + xr];
    const bool bad = lr && ((xr < 0) | (dr == 0xFFFF) | (std::abs(dr - bx) > lr_max_diff));
    dl[x] = bx >= 0 && !bad ? static_cast<float>(bx + dmin) + sub : inf;
  }
}

/// How the two sweeps of a level hand their rows to the selection. A row is selected once both
/// sweeps have finished it:
///  - by the sweep that passes it second, when the other sweep is still running: if the other had
///    finished the row before this one began it, this one keeps its sums of the row in its own row
///    buffer (cached stores) and selects from there and the other's volume as soon as it is done
///    (that row's sums are written past the caches and read back once instead of twice); if both
///    were in the row at once, the one to finish second selects it from both volumes;
///  - once a sweep has ended, the other streams every row to its volume and leaves it to be
///    selected by the ended sweep's thread, which selects behind it while it runs (so that a sweep
///    slowed by other work on its core delays the match less), or, where one thread runs both
///    sweeps in turn, by the second sweep's thread when that sweep has ended.
/// Sweep 0 is the forward one (`volumes[0]`, the selection's first operand), sweep 1 the backward.
class RowHandoff {
 public:
  using Clock = std::chrono::steady_clock;
  RowHandoff(const SelectParams& sp, int h, std::array<std::uint16_t*, 2> volumes, const std::int16_t* band_base,
             cv::Mat& disp)
      : sp_(sp),
        h_(h),
        volumes_(volumes),
        band_base_(band_base),
        disp_(disp),
        row_entries_(static_cast<std::size_t>(sp.w) * static_cast<std::size_t>(sp.dp)),
        state_(std::make_unique<std::atomic<std::uint8_t>[]>(static_cast<std::size_t>(h))) {
    for (int y = 0; y < h; ++y) state_[static_cast<std::size_t>(y)].store(kNone, std::memory_order_relaxed);
  }
  /// Sweep i's state; made by the thread that runs the sweep.
  struct Sweep {
    explicit Sweep(const SelectParams& sp)
        : row(static_cast<std::size_t>(sp.w) * static_cast<std::size_t>(sp.dp)), scratch(sp) {}
    std::vector<std::uint16_t> row;  ///< the sums of a row the other sweep has finished
    SelectScratch scratch;
    bool fused = false;      ///< the row in progress goes to `row`
    double select_ms = 0.0;  ///< time spent selecting
  };
  /// Before sweep i's first row.
  void start(int i) { started_[i].store(true, std::memory_order_seq_cst); }
  /// Where sweep i's sums of row y go (w x dp entries), and whether there (`s.fused`) with
  /// cached stores rather than streamed to the volume.
  std::uint16_t* begin_row(int i, int y, Sweep& s) const {
    s.fused = state_[static_cast<std::size_t>(y)].load(std::memory_order_acquire) == kOne &&
              !ended_[1 - i].load(std::memory_order_seq_cst);
    return s.fused ? s.row.data() : volumes_[static_cast<std::size_t>(i)] + row_offset(y);
  }
  /// Sweep i has written its sums of row y, its rows-th in sweep order, where begin_row said.
  void end_row(int i, int y, int rows, Sweep& s) {
    const std::size_t o = row_offset(y);
    auto& state = state_[static_cast<std::size_t>(y)];
    if (s.fused) {
      select(y, i == 0 ? s.row.data() : volumes_[0] + o, i == 0 ? volumes_[1] + o : s.row.data(), s);
      state.store(kSelected, std::memory_order_release);
    } else {
      stream_fence();  // this sweep's streamed sums, before another thread reads them
      if (state.fetch_add(1, std::memory_order_seq_cst) == kOne && !ended_[1 - i].load(std::memory_order_seq_cst)) {
        claim_and_select(y, s);
      }
    }
    progress_[i].store(rows, std::memory_order_release);
  }
  /// After sweep i's last row (or its failure): selects the rows both sweeps have finished and
  /// nobody has claimed, in the other sweep's order, until the other has ended; returns at once
  /// where the other has not started (one thread runs both: the other's own finish selects them).
  void finish(int i, Sweep& s) {
    ended_[i].store(true, std::memory_order_seq_cst);
    const int other = 1 - i;
    if (!started_[other].load(std::memory_order_seq_cst)) return;
    for (int k = 0, spins = 0;;) {
      if (k < progress_[other].load(std::memory_order_acquire)) {
        claim_and_select(other == 0 ? k : h_ - 1 - k, s);
        ++k;
        spins = 0;
      } else if (ended_[other].load(std::memory_order_acquire)) {
        if (k >= progress_[other].load(std::memory_order_acquire)) break;
      } else {
        spin_pause(spins++);
      }
    }
  }

 private:
  static constexpr std::uint8_t kNone = 0, kOne = 1, kBoth = 2, kSelected = 3;
  [[nodiscard]] std::size_t row_offset(int y) const { return static_cast<std::size_t>(y) * row_entries_; }
  void claim_and_select(int y, Sweep& s) {
    std::uint8_t both = kBoth;
    if (state_[static_cast<std::size_t>(y)].compare_exchange_strong(both, kSelected, std::memory_order_seq_cst)) {
      const std::size_t o = row_offset(y);
      select(y, volumes_[0] + o, volumes_[1] + o, s);
    }
  }
  void select(int y, const std::uint16_t* a, const std::uint16_t* b, Sweep& s) const {
    const auto t0 = Clock::now();
    const std::size_t px = static_cast<std::size_t>(y) * static_cast<std::size_t>(sp_.w);
    select_row(sp_, a, b, band_base_ != nullptr ? band_base_ + px : nullptr, disp_.ptr<float>(y), s.scratch);
    s.select_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  const SelectParams& sp_;
  const int h_;
  std::array<std::uint16_t*, 2> volumes_;
  const std::int16_t* band_base_;
  cv::Mat& disp_;
  std::size_t row_entries_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> state_;  ///< per row: kNone, kOne, kBoth, kSelected
  std::atomic<int> progress_[2] = {0, 0};               ///< rows each sweep has finished
  std::atomic<bool> started_[2] = {false, false}, ended_[2] = {false, false};
};

NAV4D_INLINE void sort2(float& a, float& b) {
  const float lo = a < b ? a : b;
  const float hi = a < b ? b : a;
  a = lo;
  b = hi;
}

/// Median of nine by a 19-exchange network (Paeth's median-of-9); the values end partly sorted.
NAV4D_INLINE float median9(float p0, float p1, float p2, float p3, float p4, float p5, float p6, float p7, float p8) {
  sort2(p1, p2);
  sort2(p4, p5);
  sort2(p7, p8);
  sort2(p0, p1);
  sort2(p3, p4);
  sort2(p6, p7);
  sort2(p1, p2);
  sort2(p4, p5);
  sort2(p7, p8);
  sort2(p0, p3);
  sort2(p5, p8);
  sort2(p4, p7);
  sort2(p3, p6);
  sort2(p1, p4);
  sort2(p2, p5);
  sort2(p4, p7);
  sort2(p4, p2);
  sort2(p6, p4);
  sort2(p4, p2);
  return p4;
}

/// One row of the 3x3 median over valid pixels. `a`, `b`, `c` are the rows above, at and below
/// (border replicated), padded by one column on each side, invalid pixels as -1. A valid pixel
/// takes the median of its window, or becomes invalid (inf) when most of the window is invalid;
/// invalid pixels stay invalid.
NAV4D_CLONES
void median3_row(const float* __restrict a, const float* __restrict b, const float* __restrict c, int w,
                 float* __restrict out) {
  const float inf = std::numeric_limits<float>::infinity();
  for (int x = 0; x < w; ++x) {
    const float m = median9(a[x], a[x + 1], a[x + 2], b[x], b[x + 1], b[x + 2], c[x], c[x + 1], c[x + 2]);
    out[x] = b[x + 1] < 0.0f || m < 0.0f ? inf : m;
  }
}

/// The 3x3 median over valid pixels of a disparity map (invalid = inf), in place, rows in parallel.
void median3_valid(cv::Mat& disp, WorkerPool& pool) {
  const int w = disp.cols;
  const int h = disp.rows;
  cv::Mat pad(h + 2, w + 2, CV_32F);
  pool.chunks(h, [&](int r_start, int r_end) {
    for (int y = r_start; y < r_end; ++y) {
      const float* src = disp.ptr<float>(y);
      float* dst = pad.ptr<float>(y + 1);
      for (int x = 0; x < w; ++x) dst[x + 1] = std::isinf(src[x]) ? -1.0f : src[x];
      dst[0] = dst[1];
      dst[w + 1] = dst[w];
    }
  });
  pad.row(1).copyTo(pad.row(0));
  pad.row(h).copyTo(pad.row(h + 1));
  pool.chunks(h, [&](int r_start, int r_end) {
    for (int y = r_start; y < r_end; ++y) {
      median3_row(pad.ptr<float>(y), pad.ptr<float>(y + 1), pad.ptr<float>(y + 2), w, disp.ptr<float>(y));
    }
  });
}

/// The census window's offsets (dx, dy) in code order: row-major, centre skipped.
constexpr std::array<std::pair<int, int>, kCensusW* kCensusH - 1> kCensusOffsets = [] {
  std::array<std::pair<int, int>, kCensusW * kCensusH - 1> o{};
  std::size_t i = 0;
  for (int dy = 0; dy < kCensusH; ++dy) {
    for (int dx = 0; dx < kCensusW; ++dx) {
      if (dy != kCensusH / 2 || dx != kCensusW / 2) o[i++] = {dx, dy};
    }
  }
  return o;
}();

/// Per code byte, 2^k - 1 for its k comparisons (8 but in the last byte): what census_row adds.
constexpr std::array<std::uint8_t, 8> kCensusBias = [] {
  std::array<std::uint8_t, 8> b{};
  for (std::size_t j = 0; j < 8; ++j) {
    const std::size_t k = std::min<std::size_t>(8, kCensusOffsets.size() - std::min(kCensusOffsets.size(), 8 * j));
    b[j] = static_cast<std::uint8_t>((1u << k) - 1u);
  }
  return b;
}();

/// Census bits of one row: for each window offset i (kCensusOffsets) one bit, set where the
/// neighbour is darker than the centre: of byte i / 8 of the pixel's code, the bit n - 1 - i % 8
/// (n = the byte's comparisons, 8 but in the last). The same order for both images, so Hamming
/// distances are those of any other order. Blocks of 32 pixels build each code byte in a register
/// (doubled and added to per comparison: two additions, a maximum and a compare),
/// then transpose the bytes into codes; the last pixels of the row take the scalar path. `rows`
/// points at the kCensusH padded rows around y.
NAV4D_CLONES
void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* __restrict out) {
  constexpr std::size_t n = kCensusOffsets.size();
  const std::uint8_t* center = rows[kCensusH / 2] + kCensusW / 2;
  // One block of 32 pixels from x0.
  const auto block = [&](int x0) NAV4D_LAMBDA_INLINE {
    V32b c;
    std::memcpy(&c, center + x0, sizeof c);
    std::array<V32b, 8> acc{};
#pragma GCC unroll 8
    for (std::size_t j = 0; j < 8; ++j) {
      // m = 0xFF where the neighbour is not darker (max(c, n) = n), else 0: the byte
      // accumulates sum m_i 2^(k - 1 - i) = (its bits) - (2^k - 1) modulo 256.
      V32b a{};
      const std::size_t first = 8 * j, last = std::min(n, first + 8);
#pragma GCC unroll 8
      for (std::size_t i = first; i < last; ++i) {
        V32b nb;
        std::memcpy(&nb, rows[kCensusOffsets[i].second] + kCensusOffsets[i].first + x0, sizeof nb);
        a = a + a + reinterpret_cast<V32b>((c > nb ? c : nb) == nb);
      }
      acc[j] = a + kCensusBias[j];
    }
    // Transpose: byte j of pixel x's code is acc[j][x] (bytes, then 16-bit and 32-bit pairs
    // interleaved), 16 pixels at a time.
    for (int part = 0; part < 2; ++part) {
      std::array<V8h, 8> b{};  // pairs of planes, bytes interleaved: b[2p] pixels 0-7, b[2p+1] 8-15
      for (std::size_t pr = 0; pr < 4; ++pr) {
        V16b lo, hi;
        std::memcpy(&lo, reinterpret_cast<const std::uint8_t*>(&acc[2 * pr]) + 16 * part, sizeof lo);
        std::memcpy(&hi, reinterpret_cast<const std::uint8_t*>(&acc[2 * pr + 1]) + 16 * part, sizeof hi);
        b[2 * pr] = reinterpret_cast<V8h>(
            __builtin_shufflevector(lo, hi, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23));
        b[2 * pr + 1] = reinterpret_cast<V8h>(
            __builtin_shufflevector(lo, hi, 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31));
      }
      for (std::size_t hs = 0; hs < 2; ++hs) {
        // Code bytes 0-3 and 4-7 of 8 pixels as 32-bit lanes, then paired into 64-bit codes.
        const V4w q0 = reinterpret_cast<V4w>(__builtin_shufflevector(b[hs], b[2 + hs], 0, 8, 1, 9, 2, 10, 3, 11));
        const V4w q1 = reinterpret_cast<V4w>(__builtin_shufflevector(b[hs], b[2 + hs], 4, 12, 5, 13, 6, 14, 7, 15));
        const V4w r0 = reinterpret_cast<V4w>(__builtin_shufflevector(b[4 + hs], b[6 + hs], 0, 8, 1, 9, 2, 10, 3, 11));
        const V4w r1 = reinterpret_cast<V4w>(__builtin_shufflevector(b[4 + hs], b[6 + hs], 4, 12, 5, 13, 6, 14, 7, 15));
        const std::array<V4w, 4> codes = {
            __builtin_shufflevector(q0, r0, 0, 4, 1, 5), __builtin_shufflevector(q0, r0, 2, 6, 3, 7),
            __builtin_shufflevector(q1, r1, 0, 4, 1, 5), __builtin_shufflevector(q1, r1, 2, 6, 3, 7)};
        std::memcpy(out + x0 + 16 * part + 8 * static_cast<int>(hs), codes.data(), sizeof codes);
      }
    }
  };
  int x0 = 0;
  for (; x0 + 32 <= w; x0 += 32) block(x0);
  // The row's last pixels: a block ending at the row's end (overlapping the one before, whose
  // codes it writes again), or the scalar path on rows narrower than a block. (The scalar path
  // on up to 31 pixels per row took two thirds of the census's time.)
  if (x0 < w && w >= 32) {
    block(w - 32);
    x0 = w;
  }
  for (int x = x0; x < w; ++x) {
    std::uint64_t code = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t bits = std::min<std::size_t>(8, n - i / 8 * 8);  // comparisons of this byte
      const auto [dx, dy] = kCensusOffsets[i];
      code |= static_cast<std::uint64_t>(rows[dy][x + dx] < center[x]) << (i / 8 * 8 + bits - 1 - i % 8);
    }
    out[x] = code;
  }
}

/// A gray image with the census window's border replicated around it.
cv::Mat census_padded(const cv::Mat& gray) {
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, kCensusH / 2, kCensusH / 2, kCensusW / 2, kCensusW / 2, cv::BORDER_REPLICATE);
  return padded;
}
/// The kCensusH rows of census_padded's image around image row y: census_row's input.
std::array<const std::uint8_t*, kCensusH> census_rows(const cv::Mat& padded, int y) {
  std::array<const std::uint8_t*, kCensusH> rows{};
  for (int dy = 0; dy < kCensusH; ++dy) rows[static_cast<std::size_t>(dy)] = padded.ptr<std::uint8_t>(y + dy);
  return rows;
}

/// One row of half_size: out[x] = the rounded mean of a[2x], a[2x + 1], b[2x], b[2x + 1], the
/// column 2x + 1 clamped to the row.
NAV4D_CLONES
void half_row(const std::uint8_t* __restrict a, const std::uint8_t* __restrict b, int w, int hw,
              std::uint8_t* __restrict out) {
  const int pairs = w / 2;  // output pixels with both columns inside
  for (int x = 0; x < pairs; ++x) {
    const unsigned sum = static_cast<unsigned>(a[2 * x]) + a[2 * x + 1] + b[2 * x] + b[2 * x + 1];
    out[x] = static_cast<std::uint8_t>((sum + 2) >> 2);
  }
  for (int x = pairs; x < hw; ++x) {
    const unsigned sum = 2u * a[w - 1] + 2u * b[w - 1];
    out[x] = static_cast<std::uint8_t>((sum + 2) >> 2);
  }
}

/// The pyramid's next level of a gray image: (w + 1) / 2 x (h + 1) / 2, each pixel the mean of
/// a 2 x 2 block (an odd last row or column taken twice). OpenCV's INTER_AREA gives the same on
/// even sizes, but on odd ones (741 px to 371) weighs fractional areas in every pixel and took a
/// tenth of a match.
cv::Mat half_size(const cv::Mat& g, WorkerPool& pool) {
  const int hw = (g.cols + 1) / 2, hh = (g.rows + 1) / 2;
  cv::Mat out(hh, hw, CV_8U);
  pool.chunks(hh, [&](int r_start, int r_end) {
    for (int y = r_start; y < r_end; ++y) {
      half_row(g.ptr<std::uint8_t>(2 * y), g.ptr<std::uint8_t>(std::min(2 * y + 1, g.rows - 1)), g.cols, hw,
               out.ptr<std::uint8_t>(y));
    }
  });
  return out;
}

cv::Mat to_gray(const cv::Mat& img) {
  cv::Mat g;
  if (img.channels() == 3) {
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, g, cv::COLOR_BGRA2GRAY);
  } else {
    g = img;
  }
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
  return g;
}

/// P2 of every pixel x of row `g` against its predecessor x - dx of row `gp`, 0 for the x whose
/// predecessor lies outside the row (with P2 = 0 and the predecessor's minimum 0 a step yields
/// the matching cost alone, the start of a path): adaptive, P2 / (1 + step / 8) in
/// whole numbers and at least P1 + 1, step being the two pixels' intensity difference; or P2
/// everywhere. Computed for a whole row before its pixels are swept. Vectorised: the
/// float quotient of these whole numbers (at most 8000 / 8) truncates to the integer one, as it
/// lies at least 1/263 from the next integer.
NAV4D_INLINE void p2_row(const std::uint8_t* __restrict g, const std::uint8_t* __restrict gp, int w, int dx,
                         const SgmSettings& st, std::uint16_t* __restrict out) {
  const int x0 = std::max(0, dx), x1 = std::min(w, w + dx);
  for (int x = 0; x < x0; ++x) out[x] = 0;
  for (int x = std::max(x0, x1); x < w; ++x) out[x] = 0;
  if (!st.adaptive_p2) {
    for (int x = x0; x < x1; ++x) out[x] = static_cast<std::uint16_t>(st.p2);
    return;
  }
  const int lo = st.p1 + 1;
  const auto num = static_cast<float>(st.p2 * 8);
  for (int x = x0; x < x1; ++x) {
    const int step = std::abs(static_cast<int>(g[x]) - static_cast<int>(gp[x - dx]));
    out[x] = static_cast<std::uint16_t>(std::max(lo, static_cast<int>(num / static_cast<float>(8 + step))));
  }
}

struct Dir {
  int dx;
  int dy;
};

/// The P2 rows of image row y, out + k * w for direction k of `dirs` (mirrored for the backward
/// sweep); 0 where the predecessor lies outside the image (p2_row).
NAV4D_INLINE void p2_rows_of(const cv::Mat& gray, int y, std::span<const Dir> dirs, bool forward, const SgmSettings& st,
                             std::uint16_t* __restrict out) {
  const int w = gray.cols;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const int py = y - (forward ? dirs[k].dy : -dirs[k].dy);
    if (py < 0 || py >= gray.rows) {
      std::fill_n(out + k * static_cast<std::size_t>(w), w, std::uint16_t{0});
      continue;
    }
    p2_row(gray.ptr<std::uint8_t>(y), gray.ptr<std::uint8_t>(py), w, forward ? dirs[k].dx : -dirs[k].dx, st,
           out + k * static_cast<std::size_t>(w));
  }
}

/// One sweep (forward: top-down, left-right; backward: the reverse) aggregating `dirs` (at most
/// 4) into `s`. Per pixel and vector of 16 disparities, every direction's step
///   L[d] = C[d] + min(Lp[d], Lp[d-1] + P1, Lp[d+1] + P1, min Lp + P2) - min Lp
/// is computed and the directions' sum stored once. Pixels are dp entries apart. Without a band
/// (`band_base` null) entry d is disparity index d, the lanes d >= dn hold kPad, and each
/// direction's L rows keep kLanes entries of kPad on either side. With a band, entry k of pixel p
/// is disparity index band_base[p] + k: the predecessor's L is read shifted by the difference of
/// the two bases, its rows keeping dp + kLanes entries of kPad on either side (disparities outside a
/// pixel's band cost kPad, as if their matching cost were infinite).
template <std::size_t nd, bool banded>
NAV4D_INLINE void sweep_n(const std::uint8_t* cost, RowHandoff& ho, RowHandoff::Sweep& hs, const cv::Mat& gray, int w,
                          int h, int dn, int dp, const std::int16_t* band_base, const std::vector<Dir>& dirs,
                          bool forward, const SgmSettings& st) {
  const int margin = banded ? dp + kLanes : kLanes;  // kPad entries on either side of a pixel's L
  const std::size_t stride = static_cast<std::size_t>(dp + 2 * margin);
  const std::size_t row_len = static_cast<std::size_t>(w) * stride;
  std::vector<std::uint16_t> prev(nd * row_len, kPad), cur(nd * row_len, kPad);
  std::vector<std::uint16_t> prev_min(nd * static_cast<std::size_t>(w), 0),
      cur_min(nd * static_cast<std::size_t>(w), 0);
  std::vector<std::uint16_t> zero_row(stride, kPad);
  std::fill(zero_row.begin() + margin, zero_row.begin() + margin + std::min(dn, dp), std::uint16_t{0});
  const std::vector<std::uint16_t> pad_row(stride, kPad);  // a predecessor whose band does not overlap
  const int chunks = dp / kLanes;
  V16 pad_mask{};  // kPad in the lanes of the last vector beyond the disparity range
  for (int l = 0; l < kLanes; ++l) {
    if ((chunks - 1) * kLanes + l >= dn) pad_mask[l] = kPad;
  }
  const V16 p1v = NAV4D_SPLAT(static_cast<std::uint16_t>(st.p1));
  std::vector<std::uint16_t> p2_rows(nd * static_cast<std::size_t>(w), static_cast<std::uint16_t>(st.p2));
  for (int yi = 0; yi < h; ++yi) {
    const int y = forward ? yi : h - 1 - yi;
    p2_rows_of(gray, y, std::span<const Dir>(dirs.data(), nd), forward, st, p2_rows.data());
    std::uint16_t* srow = ho.begin_row(forward ? 0 : 1, y, hs);
    for (int xi = 0; xi < w; ++xi) {
      const int x = forward ? xi : w - 1 - xi;
      const std::size_t cell = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const std::uint8_t* c = cost + cell * static_cast<std::size_t>(dp);
      std::uint16_t* sp = srow + static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
      std::array<const std::uint16_t*, nd> lp{};
      std::array<std::uint16_t*, nd> lo{};
      std::array<std::uint16_t, nd> min_lp{};
      std::array<std::uint16_t, nd> jump{};
      std::array<bool, nd> shifted{};
      for (std::size_t k = 0; k < nd; ++k) {
        // The predecessor along the path, in sweep order.
        const int px = x - (forward ? dirs[k].dx : -dirs[k].dx);
        const int py = y - (forward ? dirs[k].dy : -dirs[k].dy);
        const bool inside = px >= 0 && px < w && py >= 0 && py < h;
        std::uint16_t m = 0;
        if (!inside) {
          lp[k] = zero_row.data() + margin;
        } else {
          const auto& rows = dirs[k].dy == 0 ? cur : prev;  // horizontal: this row, else the previous
          const auto& mins = dirs[k].dy == 0 ? cur_min : prev_min;
          lp[k] = rows.data() + k * row_len + static_cast<std::size_t>(px) * stride + margin;
          m = mins[k * static_cast<std::size_t>(w) + static_cast<std::size_t>(px)];
          if constexpr (banded) {
            // Entry k here is entry k + delta of the predecessor.
            const int delta =
                band_base[cell] -
                band_base[static_cast<std::size_t>(py) * static_cast<std::size_t>(w) + static_cast<std::size_t>(px)];
            if (delta != 0) {
              shifted[k] = true;
              lp[k] = std::abs(delta) > dp ? pad_row.data() + margin : lp[k] + delta;
            }
          }
        }
        // (Outside, the predecessor is the zero row, and P2 does not matter.)
        const std::uint16_t p2 = p2_rows[k * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
        lo[k] = cur.data() + k * row_len + static_cast<std::size_t>(x) * stride + margin;
        min_lp[k] = m;
        jump[k] = static_cast<std::uint16_t>(m + p2);
      }
      // Direction by direction: each direction's chain (this pixel's L needs the previous one's
      // minimum) overlaps with the next direction's independent work.
      for (std::size_t k = 0; k < nd; ++k) {
        const V16 jv = NAV4D_SPLAT(jump[k]);
        const V16 mv = NAV4D_SPLAT(min_lp[k]);
        V16 m = NAV4D_SPLAT(0xFFFF);
        if (banded && shifted[k]) {
          // Unaligned loads of the shifted predecessor (rare along a row: bases change slowly).
          for (int j = 0; j < chunks; ++j) {
            const std::size_t o = static_cast<std::size_t>(j * kLanes);
            const V16 here = load16(lp[k] + o);
            const V16 left = load16(lp[k] + o - 1);
            const V16 right = load16(lp[k] + o + 1);
            V16 v = vmin(vmin(here, left + p1v), vmin(right + p1v, jv));
            v = v - mv + load_cost16(c + o);
            store16(lo[k] + o, v);
            m = vmin(m, v);
            store16(sp + o, k == 0 ? v : load16(sp + o) + v);
          }
        } else {
          // Lp[d-1] and Lp[d+1] by lane shifts of whole, same-offset vectors (the one before, this
          // one, the one after; the pads hold kPad): loads that straddle two stores of the previous
          // pixel would wait for those stores instead of being forwarded from them.
          V16 before = load16(lp[k] - kLanes);
          V16 here = load16(lp[k]);
          for (int j = 0; j < chunks; ++j) {
            const std::size_t o = static_cast<std::size_t>(j * kLanes);
            const V16 after = load16(lp[k] + o + kLanes);
            const V16 left =
                __builtin_shufflevector(before, here, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30);
            const V16 right =
                __builtin_shufflevector(here, after, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
            V16 v = vmin(vmin(here, left + p1v), vmin(right + p1v, jv));
            before = here;
            here = after;
            v = v - mv + load_cost16(c + o);
            if (!banded && j == chunks - 1) v = vmax(v, pad_mask);
            store16(lo[k] + o, v);
            m = vmin(m, v);
            store16(sp + o, k == 0 ? v : load16(sp + o) + v);
          }
        }
        cur_min[k * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = hmin(m);
      }
    }
    std::swap(prev, cur);
    std::swap(prev_min, cur_min);
    ho.end_row(forward ? 0 : 1, y, yi + 1, hs);
  }
}

/// Each pixel's minimum over its nc x 16 entries, for the w pixels of an L row whose pixels are
/// `stride` entries apart: 16 pixels at a time (hmin16), the rest by the butterfly.
template <std::size_t nc>
NAV4D_INLINE void row_minima(const std::uint16_t* __restrict l, int w, std::size_t stride,
                             std::uint16_t* __restrict out) {
  const auto whole = [&](int x) NAV4D_LAMBDA_INLINE {
    const std::uint16_t* p = l + static_cast<std::size_t>(x) * stride;
    V16 m = load16(p);
    for (std::size_t j = 1; j < nc; ++j) m = vmin(m, load16(p + j * kLanes));
    return m;
  };
  int x = 0;
  for (; x + 16 <= w; x += 16) {
    std::array<V16, 16> v{};
    for (int i = 0; i < 16; ++i) v[static_cast<std::size_t>(i)] = whole(x + i);
    store16(out + x, hmin16(v));
  }
  for (; x < w; ++x) out[x] = hmin(whole(x));
}

/// The path directions of the band sweeps, in the order match_level lists them: (dx, dy) of the
/// forward sweep; the backward sweep takes the opposites. All but the first come from the row
/// before in sweep order.
constexpr std::array<Dir, 4> kBandDirs = {Dir{1, 0}, Dir{0, 1}, Dir{1, 1}, Dir{-1, 1}};

/// The sweep of sweep_n for bands of one to five vectors (nc x 16 disparities): the same
/// recursion and results, each pixel's L and sum in registers, the directions known at compile
/// time (kBandDirs), and no branch per direction but the horizontal one's realignment:
///  - a path's first pixel is a step with P2 = 0 from a predecessor of minimum 0 (p2_rows_of and
///    zero minima around and before the rows), which yields the matching cost alone;
///  - the horizontal direction's L is carried in registers; a predecessor whose base differs by
///    delta is realigned through a small padded scratch;
///  - the other directions read the previous row's L at the offset delta: each pixel's L of a
///    direction is followed by more than a band of kPad entries that no store touches, so the
///    entries read outside the predecessor's band are kPad (the offset is clamped to bw + 1
///    either way, beyond which every entry read is a pad); their minima are taken a row at a
///    time (row_minima); the row's offsets, minima and P2 are planned before its pixels.
template <std::size_t nd, std::size_t nc, bool forward>
NAV4D_INLINE void sweep_band(const std::uint8_t* cost, RowHandoff& ho, RowHandoff::Sweep& hs, const cv::Mat& gray,
                             int w, int h, const std::int16_t* band_base, const SgmSettings& st) {
  static_assert(nd == 2 || nd == 4);
  static_assert(kBandDirs[1].dy == 1 && kBandDirs[2].dy == 1 && kBandDirs[3].dy == 1);
  constexpr std::size_t lanes = kLanes;
  constexpr std::size_t nr = nd - 1;       // directions read from the previous row
  constexpr std::size_t bw = nc * lanes;   // entries per pixel and direction
  constexpr std::size_t mid = bw + lanes;  // where the predecessor goes in the scratch
  constexpr int bwi = static_cast<int>(bw);
  // A direction's L of one pixel and the kPad entries after it: reads at offsets delta in
  // [-(bw + 1), bw + 1] (beyond, every entry is outside the band: delta is clamped there) and one
  // entry either side stay within the pads before and after it.
  constexpr std::size_t block = 2 * bw + lanes;
  constexpr std::size_t pixel = nr * block;  // entries per pixel in the L rows
  // Before the row's first pixel and after its last, room for reads around pixels -1 and w.
  constexpr std::size_t margin = 2 * pixel;
  const auto wz = static_cast<std::size_t>(w);
  const std::size_t wp = (wz + lanes - 1) / lanes * lanes;  // the row in whole blocks of 16 pixels
  std::vector<std::uint16_t> prev(wz * pixel + 2 * margin, kPad), cur(wz * pixel + 2 * margin, kPad);
  // Minima of direction r at r * (wp + 2) + 1 + x, zero at x = -1 and x >= w (and before row 0).
  const std::size_t mstride = wp + 2;
  std::vector<std::uint16_t> prev_min(nr * mstride, 0), cur_min(nr * mstride, 0);
  // This row's bases and the previous row's at 1 + x (x = -1 and x >= w: any value, the step
  // from there ignores it).
  std::vector<std::int16_t> row_base(wp + 2, 0), pred_base(wp + 2, 0);
  // The row's plan, made by a vectorised pass before its pixels: per block of 16 pixels, kFields
  // vectors of 16 entries, one per pixel: for each direction r from the previous row the clamped
  // difference of the bases (field r), the predecessor's minimum (nr + r) and that plus P2
  // (2 nr + r); the horizontal direction's P2 (3 nr) and base difference (3 nr + 1). A pixel's
  // step reads them at constant offsets from one pointer (the scalar loads, adds and broadcasts
  // they replace were a third of its instructions).
  constexpr std::size_t kFields = 3 * nr + 2;
  std::vector<std::uint16_t> plan(wp * kFields, 0);
  alignas(32) std::array<std::uint16_t, 2 * mid + bw> scratch{};
  scratch.fill(kPad);
  const V16 p1v = NAV4D_SPLAT(st.p1);
  const V16 padv = NAV4D_SPLAT(kPad);
  // Per direction, the P2 of every pixel of the row against its predecessor (w apart, and room
  // for the last block's reads past w).
  std::vector<std::uint16_t> p2_rows(nd * wz + lanes, 0);
  using V16s = std::int16_t __attribute__((vector_size(32)));
  const V16s hi_delta = V16s{} + static_cast<std::int16_t>(bwi + 1), lo_delta = -hi_delta;
  for (int yi = 0; yi < h; ++yi) {
    const int y = forward ? yi : h - 1 - yi;
    const std::int16_t* brow = band_base + static_cast<std::size_t>(y) * wz;
    std::copy_n(brow, wz, row_base.data() + 1);
    p2_rows_of(gray, y, std::span<const Dir>(kBandDirs.data(), nd), forward, st, p2_rows.data());
    for (std::size_t x0 = 0; x0 < wp; x0 += lanes) {
      std::uint16_t* pl = plan.data() + x0 * kFields;
      const auto vload = [](const void* q) NAV4D_LAMBDA_INLINE {
        V16 v;
        std::memcpy(&v, q, sizeof v);
        return v;
      };
      const auto sload = [](const void* q) NAV4D_LAMBDA_INLINE {
        V16s v;
        std::memcpy(&v, q, sizeof v);
        return v;
      };
      const V16s here_b = sload(row_base.data() + 1 + x0);
      for (std::size_t r = 0; r < nr; ++r) {
        const int dx = forward ? kBandDirs[r + 1].dx : -kBandDirs[r + 1].dx;
        const std::ptrdiff_t px0 = static_cast<std::ptrdiff_t>(x0) - dx;
        const V16s d = here_b - sload(pred_base.data() + 1 + px0);
        const V16s dc = d < lo_delta ? lo_delta : (d > hi_delta ? hi_delta : d);
        const V16 mv = vload(prev_min.data() + r * mstride + static_cast<std::size_t>(1 + px0));
        store16(pl + r * lanes, __builtin_convertvector(dc, V16));
        store16(pl + (nr + r) * lanes, mv);
        store16(pl + (2 * nr + r) * lanes, mv + vload(p2_rows.data() + (r + 1) * wz + x0));
      }
      store16(pl + 3 * nr * lanes, vload(p2_rows.data() + x0));
      // The horizontal predecessor is x - 1 forward, x + 1 backward; the first pixel's own base.
      const V16s hb = sload(row_base.data() + 1 + x0 - (forward ? 1 : -1));
      store16(pl + (3 * nr + 1) * lanes, __builtin_convertvector(here_b - hb, V16));
    }
    // The row's first pixel in sweep order starts the horizontal path from its own base.
    const std::size_t first = forward ? 0 : wz - 1;
    plan[(first / lanes) * (kFields * lanes) + (3 * nr + 1) * lanes + first % lanes] = 0;
    const std::uint16_t* lp = prev.data() + margin;
    std::uint16_t* lc = cur.data() + margin;
    std::uint16_t* srow = ho.begin_row(forward ? 0 : 1, y, hs);
    const bool fused = hs.fused;
    // The horizontal direction (k = 0) is carried in registers from pixel to pixel: its L and its
    // minimum in every lane, so that the chain from one pixel to the next holds no store, load or
    // scalar extraction.
    std::array<V16, nc> h_l{};
    V16 h_min{};
    for (int xi = 0; xi < w; ++xi) {
      const int x = forward ? xi : w - 1 - xi;
      const auto xz = static_cast<std::size_t>(x);
      const std::size_t cell = static_cast<std::size_t>(y) * wz + xz;
      const std::uint16_t* pl = plan.data() + (xz / lanes) * (kFields * lanes) + xz % lanes;
      std::array<V16, nc> c{}, acc{};
      for (std::size_t j = 0; j < nc; ++j) c[j] = load_cost16(cost + cell * bw + j * lanes);
      {  // the horizontal direction
        std::array<V16, nc> here{}, left{}, right{};
        const int delta = static_cast<std::int16_t>(pl[(3 * nr + 1) * lanes]);
        if (delta == 0) {
          here = h_l;
          for (std::size_t j = 0; j < nc; ++j) {
            left[j] = __builtin_shufflevector(j == 0 ? padv : here[j - 1], here[j], 15, 16, 17, 18, 19, 20, 21, 22, 23,
                                              24, 25, 26, 27, 28, 29, 30);
            right[j] = __builtin_shufflevector(here[j], j == nc - 1 ? padv : here[j + 1], 1, 2, 3, 4, 5, 6, 7, 8, 9, 10,
                                               11, 12, 13, 14, 15, 16);
          }
        } else if (delta >= -bwi && delta <= bwi) {
          for (std::size_t j = 0; j < nc; ++j) store16(scratch.data() + mid + j * lanes, h_l[j]);
          for (std::size_t j = 0; j < nc; ++j) {
            const std::uint16_t* r = scratch.data() + mid + j * lanes + delta;
            here[j] = load16(r);
            left[j] = load16(r - 1);
            right[j] = load16(r + 1);
          }
        } else {
          here.fill(padv);
          left.fill(padv);
          right.fill(padv);
        }
        // min(X, m + P2) - m + C as min(X + C - m, P2 + C): X, a minimum of the predecessor's
        // entries (or pads), is at least their minimum m; so written, two operations (not four)
        // lie between one pixel's minimum and the next pixel's L, the chain along the row.
        const V16 p2v = NAV4D_SPLAT(pl[3 * nr * lanes]);
        V16 m{};
        for (std::size_t j = 0; j < nc; ++j) {
          acc[j] = vmin(vmin(here[j], vmin(left[j], right[j]) + p1v) + c[j] - h_min, p2v + c[j]);
          m = j == 0 ? acc[j] : vmin(m, acc[j]);
        }
        h_l = acc;
        h_min = hmin_all(m);
      }
      // One direction from the previous row; k is a constant, so are its offsets.
      // Always inlined: a lambda does not inherit the target of the clone it is defined in.
      const auto step = [&]<std::size_t k>() NAV4D_LAMBDA_INLINE {
        constexpr int dx = forward ? kBandDirs[k].dx : -kBandDirs[k].dx;
        constexpr std::size_t r = k - 1;
        constexpr std::ptrdiff_t at = static_cast<std::ptrdiff_t>(r * block) - dx * static_cast<std::ptrdiff_t>(pixel);
        const std::uint16_t* q =
            lp + static_cast<std::ptrdiff_t>(xz * pixel) + at + static_cast<std::int16_t>(pl[r * lanes]);
        // Broadcasts straight from memory (one instruction each).
        const V16 mv = NAV4D_SPLAT(pl[(nr + r) * lanes]);
        const V16 jv = NAV4D_SPLAT(pl[(2 * nr + r) * lanes]);
        std::uint16_t* out = lc + xz * pixel + r * block;
        for (std::size_t j = 0; j < nc; ++j) {
          const V16 here = load16(q + j * lanes);
          const V16 left = load16(q + j * lanes - 1);
          const V16 right = load16(q + j * lanes + 1);
          const V16 v = vmin(vmin(here, vmin(left, right) + p1v), jv) - mv + c[j];
          store16(out + j * lanes, v);
          acc[j] += v;
        }
      };
      [&]<std::size_t... K>(std::index_sequence<K...>) NAV4D_LAMBDA_INLINE { (step.template operator()<K + 1>(), ...); }
      (std::make_index_sequence<nr>{});
      std::uint16_t* out = srow + xz * bw;
      if (fused) {
        for (std::size_t j = 0; j < nc; ++j) store16(out + j * lanes, acc[j]);
      } else {
        for (std::size_t j = 0; j < nc; ++j) stream16(out + j * lanes, acc[j]);
      }
    }
    for (std::size_t r = 0; r < nr; ++r) row_minima<nc>(lc + r * block, w, pixel, cur_min.data() + r * mstride + 1);
    std::swap(prev, cur);
    std::swap(prev_min, cur_min);
    std::swap(row_base, pred_base);  // this row's bases are the next one's predecessors'
    ho.end_row(forward ? 0 : 1, y, yi + 1, hs);
  }
}

/// The band sweep for nd directions and bands of nc vectors, in the given order.
template <std::size_t nd, std::size_t nc>
NAV4D_INLINE void sweep_band_dir(const std::uint8_t* cost, RowHandoff& ho, RowHandoff::Sweep& hs, const cv::Mat& gray,
                                 int w, int h, const std::int16_t* band_base, bool forward, const SgmSettings& st) {
  if (forward) {
    sweep_band<nd, nc, true>(cost, ho, hs, gray, w, h, band_base, st);
  } else {
    sweep_band<nd, nc, false>(cost, ho, hs, gray, w, h, band_base, st);
  }
}

/// The band sweep of 4 or 2 directions per sweep, for bands of nc vectors.
template <std::size_t nc>
NAV4D_INLINE void sweep_band_paths(std::size_t directions, const std::uint8_t* cost, RowHandoff& ho,
                                   RowHandoff::Sweep& hs, const cv::Mat& gray, int w, int h,
                                   const std::int16_t* band_base, bool forward, const SgmSettings& st) {
  if (directions == 4) {
    sweep_band_dir<4, nc>(cost, ho, hs, gray, w, h, band_base, forward, st);
  } else {
    sweep_band_dir<2, nc>(cost, ho, hs, gray, w, h, band_base, forward, st);
  }
}

NAV4D_CLONES
void sweep(const std::uint8_t* cost, RowHandoff& ho, RowHandoff::Sweep& hs, const cv::Mat& gray, int w, int h, int dn,
           int dp, const std::int16_t* band_base, const std::vector<Dir>& dirs, bool forward, const SgmSettings& st) {
  const bool band_dirs = std::equal(dirs.begin(), dirs.end(), kBandDirs.begin(),
                                    [](const Dir& a, const Dir& b) { return a.dx == b.dx && a.dy == b.dy; });
  if (band_base != nullptr && band_dirs && dp <= kBandVectors * kLanes) {
    switch (dp / kLanes) {
      case 1: sweep_band_paths<1>(dirs.size(), cost, ho, hs, gray, w, h, band_base, forward, st); break;
      case 2: sweep_band_paths<2>(dirs.size(), cost, ho, hs, gray, w, h, band_base, forward, st); break;
      case 3: sweep_band_paths<3>(dirs.size(), cost, ho, hs, gray, w, h, band_base, forward, st); break;
      case 4: sweep_band_paths<4>(dirs.size(), cost, ho, hs, gray, w, h, band_base, forward, st); break;
      default: sweep_band_paths<5>(dirs.size(), cost, ho, hs, gray, w, h, band_base, forward, st); break;
    }
  } else if (band_base != nullptr) {
    if (dirs.size() == 4) {
      sweep_n<4, true>(cost, ho, hs, gray, w, h, dn, dp, band_base, dirs, forward, st);
    } else {
      sweep_n<2, true>(cost, ho, hs, gray, w, h, dn, dp, band_base, dirs, forward, st);
    }
  } else if (dirs.size() == 4) {
    sweep_n<4, false>(cost, ho, hs, gray, w, h, dn, dp, band_base, dirs, forward, st);
  } else {
    sweep_n<2, false>(cost, ho, hs, gray, w, h, dn, dp, band_base, dirs, forward, st);
  }
}

}  // namespace

void SgmSettings::validate(const cv::Size& size) const {
  if (num_disparities < 1 || num_disparities > 256) {
    throw InvalidArgument("num_disparities = " + std::to_string(num_disparities) + " must be in [1, 256]");
  }
  if (min_disparity < 0) {
    throw InvalidArgument("min_disparity = " + std::to_string(min_disparity) + " must be >= 0");
  }
  if (min_disparity + num_disparities >= size.width) {
    throw InvalidArgument("disparity range " + std::to_string(min_disparity) + ".." +
                          std::to_string(min_disparity + num_disparities) + " must be narrower than the image width " +
                          std::to_string(size.width));
  }
  if (paths != 4 && paths != 8) throw InvalidArgument("paths = " + std::to_string(paths) + " must be 4 or 8");
  if (coarse_paths != 0 && coarse_paths != 4 && coarse_paths != 8) {
    throw InvalidArgument("coarse_paths = " + std::to_string(coarse_paths) + " must be 0 (as paths), 4 or 8");
  }
  if (p1 < 0 || p2 <= p1 || p2 > 1000) {
    throw InvalidArgument("penalties must satisfy 0 <= P1 < P2 <= 1000; got P1 = " + std::to_string(p1) +
                          ", P2 = " + std::to_string(p2));
  }
  if (median != 0 && median != 3 && median != 5) {
    throw InvalidArgument("median = " + std::to_string(median) + " must be 0, 3 or 5");
  }
  if (threads < 1 || threads > 64)
    throw InvalidArgument("threads = " + std::to_string(threads) + " must be in [1, 64]");
  if (uniqueness_percent < 0 || uniqueness_percent > 100) {
    throw InvalidArgument("uniqueness_percent must be in [0, 100]");
  }
  if (levels < 0 || levels > 4) throw InvalidArgument("levels = " + std::to_string(levels) + " must be in [0, 4]");
  if (band < kLanes || band > 256 || band % kLanes != 0) {
    throw InvalidArgument("band = " + std::to_string(band) + " must be a multiple of 16 in [16, 256]");
  }
}

SgmMatcher::SgmMatcher(SgmSettings settings) : s_(settings), pool_(std::make_unique<WorkerPool>(settings.threads)) {}

SgmMatcher::~SgmMatcher() = default;
SgmMatcher::SgmMatcher(SgmMatcher&&) noexcept = default;
SgmMatcher& SgmMatcher::operator=(SgmMatcher&&) noexcept = default;

bool SgmMatcher::uses_vector_popcount() { return hamming_kernel() == HammingKernel::kVpopcnt; }

bool SgmMatcher::uses_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

cv::Mat SgmMatcher::match_level(const cv::Mat& gl, const cv::Mat& gr, int dmin, int dn, int band, int paths,
                                Stages& t) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t0 = Clock::now();
  const int w = gl.cols;
  const int h = gl.rows;
  const std::size_t cells = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const bool banded = band > 0;
  const int span = padded_disparities(dn);  // the whole range, padded
  const int dp = banded ? band : span;      // entries per pixel in the volumes
  const int lanes = banded ? band : dn;     // of which real disparities
  const std::int16_t* base = banded ? base_.data() : nullptr;
  const std::size_t vol = cells * static_cast<std::size_t>(dp);
  if (capacity_ < vol) {
    // Uninitialised (every entry is written before it is read) and advised as huge pages: the
    // volumes are 100+ MB, and zeroing or first-touching them in 4 KiB pages would cost more
    // than matching.
    cost_ = std::make_unique_for_overwrite<std::uint8_t[]>(vol);
    sum_a_ = std::make_unique_for_overwrite<std::uint16_t[]>(vol);
    sum_b_ = std::make_unique_for_overwrite<std::uint16_t[]>(vol);
    advise_huge_pages(cost_.get(), vol);
    advise_huge_pages(sum_a_.get(), vol * sizeof(std::uint16_t));
    advise_huge_pages(sum_b_.get(), vol * sizeof(std::uint16_t));
    capacity_ = vol;
  }
  // Matching cost: Hamming distance of census codes (9x7 window), left x matches right x - d.
  // Each row's codes are computed where its costs are, into the thread's row buffers: no code
  // image is written to memory and read back.
  const cv::Mat padded_l = census_padded(gl), padded_r = census_padded(gr);
  pool_->chunks(h, [&](int r_start, int r_end) {
    std::vector<std::uint64_t> rev(static_cast<std::size_t>(w + dmin + span));
    std::vector<std::uint64_t> codes_l(static_cast<std::size_t>(w)), codes_r(static_cast<std::size_t>(w));
    for (int y = r_start; y < r_end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      census_row(census_rows(padded_l, y).data(), w, codes_l.data());
      census_row(census_rows(padded_r, y).data(), w, codes_r.data());
      cost_row(codes_l.data(), codes_r.data(), w, dp, dmin, span, base != nullptr ? base + row : nullptr, rev.data(),
               cost_.get() + row * static_cast<std::size_t>(dp));
    }
  });
  const auto t1 = Clock::now();
  std::vector<Dir> fwd = {{1, 0}, {0, 1}};
  if (paths == 8) {
    fwd.push_back({1, 1});
    fwd.push_back({-1, 1});
  }
  // Backward sweep mirrors the directions.
  const std::vector<Dir>& bwd = fwd;
  // Winner takes all, subpixel parabola, uniqueness, left-right check.
  cv::Mat disp(h, w, CV_32F);
  SelectParams sp;
  sp.w = w;
  sp.lanes = lanes;
  sp.dp = dp;
  sp.span = span;
  sp.range = dn;
  sp.dmin = dmin;
  sp.max_total = paths * (kCensusW * kCensusH - 1 + s_.p2);
  sp.reject_edges = s_.reject_band_edges;
  sp.reject_ends = s_.reject_range_ends;
  sp.uniqueness = s_.uniqueness_percent;
  sp.lr_max_diff = s_.lr_max_diff;
  sp.right_search = s_.right_view == RightView::kSearch;
  // The forward sweep and the backward one, on two threads when there are two; each row is
  // selected by the sweep that finishes it second (RowHandoff), so the selection runs within the
  // sweeps. The stage times split the sweeps' time by the longer of the two threads' selections.
  RowHandoff handoff(sp, h, {sum_a_.get(), sum_b_.get()}, base, disp);
  std::array<double, 2> select_ms{};
  pool_->chunks(2, [&](int first, int last) {
    for (int i = first; i < last; ++i) {
      RowHandoff::Sweep hs(sp);
      handoff.start(i);
      try {
        sweep(cost_.get(), handoff, hs, gl, w, h, dn, dp, base, i == 0 ? fwd : bwd, i == 0, s_);
      } catch (...) {
        handoff.finish(i, hs);  // (the other sweep's rows)
        throw;
      }
      handoff.finish(i, hs);
      select_ms[static_cast<std::size_t>(i)] = hs.select_ms;
    }
  });
  const auto t2 = Clock::now();
  const double sweeps = ms(t1, t2), selecting = std::min(sweeps, std::max(select_ms[0], select_ms[1]));
  t.cost += ms(t0, t1);
  t.aggregate += sweeps - selecting;
  t.select += selecting;
  return disp;
}

void SgmMatcher::check_pair(const cv::Mat& left, const cv::Mat& right) const {
  if (left.empty() || right.empty()) throw InvalidArgument("stereo images must not be empty");
  if (left.size() != right.size()) {
    throw InvalidArgument("left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " but right image is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  }
  if (left.channels() != right.channels()) {
    throw InvalidArgument("left and right images have different channel counts (" + std::to_string(left.channels()) +
                          " vs " + std::to_string(right.channels()) + ")");
  }
  s_.validate(left.size());
}

DisparityResult SgmMatcher::match(const cv::Mat& left, const cv::Mat& right) {
  check_pair(left, right);
  const auto t0 = std::chrono::steady_clock::now();
  const int dn = s_.num_disparities;
  const int dmin = s_.min_disparity;
  // The pyramid: level i is 1/2^i of the size and searches [dmin >> i, ceil((dmin + dn) / 2^i)).
  std::vector<cv::Mat> pl{to_gray(left)}, pr{to_gray(right)};
  const auto range_at = [&](int i) {
    const int lo = dmin >> i;
    const int hi = (dmin + dn + (1 << i) - 1) >> i;
    return std::pair{lo, hi - lo};
  };
  // Refine only where the band is narrower than the level's range, on levels the range fits.
  int top = 0;
  while (top < s_.levels && range_at(top).second > s_.band) {
    const cv::Mat& g = pl.back();
    const cv::Size half((g.cols + 1) / 2, (g.rows + 1) / 2);
    const auto [lo, n] = range_at(top + 1);
    if (lo + n >= half.width || half.height < kCensusH) break;
    pl.push_back(half_size(g, *pool_));
    pr.push_back(half_size(pr.back(), *pool_));
    ++top;
  }
  Stages st;
  st.cost = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  cv::Mat disp;
  for (int i = top; i >= 0; --i) {
    auto [lo, n] = range_at(i);
    const auto li = static_cast<std::size_t>(i);
    int band = 0;  // the whole range
    const auto tb = std::chrono::steady_clock::now();
    if (i < top) {
      base_ = band_bases(disp, pl[li].size(), lo, n, s_.band, pool_.get());
      band = s_.band;
    } else if (top > 0 && padded_disparities(n) <= kBandVectors * kLanes && lo + padded_disparities(n) < pl[li].cols) {
      // The coarsest level's whole range, widened to whole vectors, as one band from 0: the
      // register kernels apply (the finer bands are clamped to the finer ranges).
      n = padded_disparities(n);
      band = n;
      base_.assign(pl[li].total(), 0);
    }
    st.cost += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tb).count();
    const int paths = i == top && top > 0 && s_.coarse_paths > 0 ? s_.coarse_paths : s_.paths;
    disp = match_level(pl[li], pr[li], lo, n, band, paths, st);
    if (i > 0) {
      // The coarse map that places the next level's bands: smoothed, holes filled.
      const auto tf = std::chrono::steady_clock::now();
      median3_valid(disp, *pool_);
      fill_invalid(disp);
      st.filter += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tf).count();
    }
  }
  return finish(std::move(disp), st, t0);
}

DisparityResult SgmMatcher::match_in_bands(const cv::Mat& left, const cv::Mat& right, const cv::Mat& bases) {
  check_pair(left, right);
  const int hi = s_.num_disparities - s_.band;
  if (bases.type() != CV_16S || bases.size() != left.size()) {
    throw InvalidArgument("band bases must be a CV_16S map of the image size " + std::to_string(left.cols) + "x" +
                          std::to_string(left.rows));
  }
  if (hi < 0) {
    throw InvalidArgument("band = " + std::to_string(s_.band) + " is wider than the disparity range " +
                          std::to_string(s_.num_disparities));
  }
  double lo_v = 0, hi_v = 0;
  cv::minMaxLoc(bases, &lo_v, &hi_v);
  if (lo_v < 0 || hi_v > hi) {
    throw InvalidArgument("band bases must lie in [0, " + std::to_string(hi) + "]; found " + fmt_num(lo_v) + ".." +
                          fmt_num(hi_v));
  }
  const auto t0 = std::chrono::steady_clock::now();
  base_.resize(bases.total());
  for (int y = 0; y < bases.rows; ++y) {
    std::memcpy(base_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(bases.cols),
                bases.ptr<std::int16_t>(y), static_cast<std::size_t>(bases.cols) * sizeof(std::int16_t));
  }
  Stages st;
  cv::Mat disp =
      match_level(to_gray(left), to_gray(right), s_.min_disparity, s_.num_disparities, s_.band, s_.paths, st);
  return finish(std::move(disp), st, t0);
}

DisparityResult SgmMatcher::finish(cv::Mat disp, const Stages& st, std::chrono::steady_clock::time_point t0) const {
  using Clock = std::chrono::steady_clock;
  const float inf = std::numeric_limits<float>::infinity();
  const auto t3 = Clock::now();
  if (s_.median == 3) {
    median3_valid(disp, *pool_);
  } else if (s_.median > 0) {
    // Median over valid pixels only: invalid become -1 for the filter, then back to inf.
    const cv::Mat invalid = disp == inf;
    disp.setTo(-1.0f, invalid);
    cv::Mat med;
    cv::medianBlur(disp, med, s_.median);
    med.copyTo(disp, ~invalid);
    disp.setTo(inf, invalid | (med < 0));
  }
  if (s_.speckle_window > 0) {
    cv::Mat d16;
    disp.convertTo(d16, CV_16S, 16.0);
    d16.setTo(-16, disp == inf);
    cv::filterSpeckles(d16, -16, s_.speckle_window, s_.speckle_range * 16.0);
    disp.setTo(inf, d16 == -16);
  }
  if (s_.fill) fill_invalid(disp);
  const auto t4 = Clock::now();
  DisparityResult out;
  out.valid_share = static_cast<double>(cv::countNonZero(disp != inf)) / static_cast<double>(disp.total());
  out.disparity = std::move(disp);
  out.cost_ms = st.cost;
  out.aggregate_ms = st.aggregate;
  out.select_ms = st.select;
  out.filter_ms = st.filter + std::chrono::duration<double, std::milli>(t4 - t3).count();
  out.compute_ms = std::chrono::duration<double, std::milli>(t4 - t0).count();
  return out;
}

/// The first disparity index (relative to dmin) of each fine pixel's band of `band`: the fine
/// disparities 2 d_c of the coarse pixel under it and its 3x3 neighbours (invalid ones left out)
/// with a margin of 2 px, centred when they fit in the band, else the band centred on the pixel's
/// own coarse disparity; clamped to the range [0, dn - band). A coarse map without any valid
/// pixel centres every band on the middle of the range.
std::vector<std::int16_t> band_bases(const cv::Mat& coarse, cv::Size fine, int dmin, int dn, int band,
                                     WorkerPool* pool) {
  if (coarse.empty() || coarse.type() != CV_32F) {
    throw InvalidArgument("band_bases needs a non-empty CV_32F coarse disparity map");
  }
  if (fine.width <= 0 || fine.height <= 0 || band < 1 || band > dn) {
    throw InvalidArgument("band_bases: band " + std::to_string(band) + " must be in [1, " + std::to_string(dn) +
                          "] and the fine size positive");
  }
  WorkerPool here(1);  // the calling thread alone, without a pool
  WorkerPool& workers = pool != nullptr ? *pool : here;
  const int w = fine.width;
  const int h = fine.height;
  const int wc = coarse.cols;
  const int hc = coarse.rows;
  // The 3x3 minimum and maximum of the valid coarse disparities, separably: along each row
  // first (invalid: +inf for the minimum, -inf for the maximum), then across three rows.
  const float inf = std::numeric_limits<float>::infinity();
  const std::size_t nc = static_cast<std::size_t>(wc) * static_cast<std::size_t>(hc);
  std::vector<float> row_lo(nc), row_hi(nc);
  workers.chunks(hc, [&](int yc0, int yc1) {
    for (int yc = yc0; yc < yc1; ++yc) {
      const float* row = coarse.ptr<float>(yc);
      float* lo = row_lo.data() + static_cast<std::size_t>(yc) * static_cast<std::size_t>(wc);
      float* hi = row_hi.data() + static_cast<std::size_t>(yc) * static_cast<std::size_t>(wc);
      // A disparity that is not below +inf (inf, NaN) counts as +inf for the minimum and -inf
      // for the maximum. The interior from three contiguous reads (vectorised), the ends apart.
      const auto down = [&](float v) { return v < inf ? v : inf; };
      const auto up = [&](float v) { return v < inf ? v : -inf; };
      for (int xc = 1; xc + 1 < wc; ++xc) {
        lo[xc] = std::min(std::min(down(row[xc - 1]), down(row[xc])), down(row[xc + 1]));
        hi[xc] = std::max(std::max(up(row[xc - 1]), up(row[xc])), up(row[xc + 1]));
      }
      for (const int xc : {0, wc - 1}) {
        const float a = row[std::max(xc - 1, 0)], b = row[xc], c = row[std::min(xc + 1, wc - 1)];
        lo[xc] = std::min(std::min(down(a), down(b)), down(c));
        hi[xc] = std::max(std::max(up(a), up(b)), up(c));
      }
    }
  });
  // Per coarse pixel: the band's first fine disparity index.
  std::vector<std::int16_t> per_coarse(nc);
  const int hi_base = dn - band;
  const double dinf = std::numeric_limits<double>::infinity();
  workers.chunks(hc, [&](int yc0, int yc1) {
    for (int yc = yc0; yc < yc1; ++yc) {
      std::array<const float*, 3> lo_rows{}, hi_rows{};
      for (int dy = -1; dy <= 1; ++dy) {
        const auto o = static_cast<std::size_t>(std::clamp(yc + dy, 0, hc - 1)) * static_cast<std::size_t>(wc);
        lo_rows[static_cast<std::size_t>(dy + 1)] = row_lo.data() + o;
        hi_rows[static_cast<std::size_t>(dy + 1)] = row_hi.data() + o;
      }
      const float* own_row = coarse.ptr<float>(yc);
      for (int xc = 0; xc < wc; ++xc) {
        const double lo = std::min({lo_rows[0][xc], lo_rows[1][xc], lo_rows[2][xc]});
        const double hi = std::max({hi_rows[0][xc], hi_rows[1][xc], hi_rows[2][xc]});
        const double own = own_row[xc];
        // Fine disparity; selects instead of branches (the discarded arms of an all-invalid
        // neighbourhood compute with infinities, harmlessly), so the loop vectorises.
        const double flo = 2.0 * lo - 2.0;
        const double fhi = 2.0 * hi + 2.0;
        const double apart = 2.0 * (own < dinf ? own : 0.5 * (lo + hi));
        const double around = fhi - flo + 1.0 <= band ? 0.5 * (flo + fhi) : apart;
        const double centre = lo < dinf ? around : 0.5 * (dmin + dn);
        // Rounded half up (as lround for the values that survive the clamp), without a libm call.
        const int b = static_cast<int>(std::floor(centre - dmin - 0.5 * (band - 1) + 0.5));
        per_coarse[static_cast<std::size_t>(yc) * static_cast<std::size_t>(wc) + static_cast<std::size_t>(xc)] =
            static_cast<std::int16_t>(std::clamp(b, 0, hi_base));
      }
    }
  });
  std::vector<std::int16_t> out(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  workers.chunks(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const std::int16_t* src =
          per_coarse.data() + static_cast<std::size_t>(std::min(y / 2, hc - 1)) * static_cast<std::size_t>(wc);
      std::int16_t* dst = out.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      // Fine column x takes coarse column min(x / 2, wc - 1): pairs of stores while x / 2 is a
      // coarse column (all but an odd last one when wc = (w + 1) / 2), then one by one.
      const int pairs = std::min(w / 2, wc);
      for (int i = 0; i < pairs; ++i) {
        dst[2 * i] = src[i];
        dst[2 * i + 1] = src[i];
      }
      for (int x = 2 * pairs; x < w; ++x) dst[x] = src[std::min(x / 2, wc - 1)];
    }
  });
  return out;
}

void fill_invalid(cv::Mat& disparity) {
  CV_Assert(disparity.type() == CV_32F);
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    const int w = disparity.cols;
    std::vector<float> left(static_cast<std::size_t>(w)), right(static_cast<std::size_t>(w));
    float last = std::numeric_limits<float>::infinity();
    for (int x = 0; x < w; ++x) {
      if (std::isfinite(d[x])) last = d[x];
      left[static_cast<std::size_t>(x)] = last;
    }
    last = std::numeric_limits<float>::infinity();
    for (int x = w - 1; x >= 0; --x) {
      if (std::isfinite(d[x])) last = d[x];
      right[static_cast<std::size_t>(x)] = last;
    }
    for (int x = 0; x < w; ++x) {
      if (!std::isfinite(d[x])) d[x] = std::min(left[static_cast<std::size_t>(x)], right[static_cast<std::size_t>(x)]);
    }
  }
}

}  // namespace nav4d::stereo
