/// @file
/// @brief The matcher's vocabulary (private to stereo): the volumes' constants, GCC vector types
/// of one AVX2 register and the helpers every stage shares (loads, stores, lane minima), with the
/// clone and inlining attributes of the kernels.
#pragma once
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <span>
#include <utility>
#include <vector>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif
#include <opencv2/core.hpp>

namespace nav4d::stereo::detail {

inline constexpr std::uint16_t kPad = 0x3FFF;  // sentinel beyond the disparity range
inline constexpr int kCensusW = 9;
inline constexpr int kCensusH = 7;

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

inline constexpr int kLanes = 16;  // disparities per vector step (16 x uint16 = one AVX2 register)
/// The widest band the register kernels take, in vectors (80 disparities: the coarse level of
/// a 160-disparity range); wider bands take the general sweep.
inline constexpr int kBandVectors = 5;

/// Disparity slots per pixel in the volumes: num_disparities rounded up to whole vectors.
inline int padded_disparities(int dn) { return (dn + kLanes - 1) / kLanes * kLanes; }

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

}  // namespace nav4d::stereo::detail
