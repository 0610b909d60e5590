/// @file
/// @brief Semi-global matching (Hirschmüller 2008) on census costs (Zabih & Woodfill 1994).
#include "nav4d/stereo/sgm_matcher.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "nav4d/core/error.hpp"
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
#else
#define NAV4D_INLINE inline
#endif

constexpr int kLanes = 16;  // disparities per vector step (16 x uint16 = one AVX2 register)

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
NAV4D_INLINE V16 vmin(V16 a, V16 b) { return a < b ? a : b; }
NAV4D_INLINE V16 vmax(V16 a, V16 b) { return a > b ? a : b; }
NAV4D_INLINE V16 splat(std::uint16_t x) {
  // Lane 0 shuffled to all lanes: one broadcast (a scalar + vector sum became 16 inserts).
  V16 v{};
  v[0] = x;
  return __builtin_shufflevector(v, v, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
}
NAV4D_INLINE std::uint16_t hmin(V16 v) {
  v = vmin(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  v = vmin(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11));
  v = vmin(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13));
  v = vmin(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
  return v[0];
}

/// Hamming costs of one row: out[x * dp + d] = popcount(cl[x] ^ cr[x - d - dmin]) for d < dp
/// (the padded range; entries d >= num_disparities are never selected). `rev` holds the right
/// row reversed and extended by dp copies of its first column (the border), so that the codes of
/// one pixel's disparities are contiguous: cr[x - d - dmin] = rev[w - 1 - x + dmin + d].
NAV4D_CLONES
void cost_row(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dp, int dmin,
              std::uint64_t* __restrict rev, std::uint8_t* __restrict out) {
  for (int i = 0; i < w; ++i) rev[i] = cr[w - 1 - i];
  for (int i = w; i < w + dmin + dp; ++i) rev[i] = cr[0];
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const std::uint64_t a = cl[x];
    const std::uint64_t* r = rev + (w - 1 - x + dmin);
    for (int d = 0; d < dp; ++d) c[d] = static_cast<std::uint8_t>(__builtin_popcountll(a ^ r[d]));
  }
}

/// Winner takes all on one row: the sum of both sweeps' costs, the left disparities with subpixel
/// parabola and the uniqueness test, and the left-right check (invalid = inf). Pixels are dp
/// entries apart. The right view's winners (right pixel xr sees left pixel xr + d + dmin):
///  - search: the minimum over all d for every right pixel, as in Hirschmüller's paper;
///  - from the left: right pixel xr keeps the disparity of the cheapest left pixel whose winner
///    lands on it, as OpenCV's StereoSGBM does (cheaper, more permissive).
/// `best` is scratch of w entries, `cost_r` and `disp_r` of w + 2 dp + dmin (entry xr at
/// xr + dp + dmin, so that the blocks of the search stay inside).
NAV4D_CLONES
void select_row(const std::uint16_t* __restrict sa, const std::uint16_t* __restrict sb, int w, int dn, int dp,
                int dmin, int uniqueness, int lr_max_diff, bool right_search, float* __restrict dl,
                int* __restrict best, std::uint16_t* __restrict cost_r, std::uint16_t* __restrict disp_r) {
  const float inf = std::numeric_limits<float>::infinity();
  const int chunks = dp / kLanes;
  const int off = dp + dmin;
  for (int i = 0; i < w + 2 * dp + dmin; ++i) {
    cost_r[i] = 0xFFFF;
    disp_r[i] = 0xFFFF;  // none
  }
  V16 lane{};  // 0, 1, ..., 15
  V16 pad{};   // 0xFFFF in the lanes of the last vector beyond the disparity range
  for (int l = 0; l < kLanes; ++l) {
    lane[l] = static_cast<std::uint16_t>(l);
    if ((chunks - 1) * kLanes + l >= dn) pad[l] = 0xFFFF;
  }
  const V16 rev_lane = __builtin_shufflevector(lane, lane, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int x = 0; x < w; ++x) {
    const std::size_t o = static_cast<std::size_t>(x) * static_cast<std::size_t>(dp);
    const std::uint16_t* a = sa + o;
    const std::uint16_t* b = sb + o;
    const auto total = [&](int d) { return static_cast<std::uint16_t>(a[d] + b[d]); };
    V16 mv = splat(0xFFFF);
    for (int j = 0; j < chunks; ++j) {
      const std::size_t jo = static_cast<std::size_t>(j * kLanes);
      V16 t = load16(a + jo) + load16(b + jo);
      if (j == chunks - 1) t = vmax(t, pad);
      mv = vmin(mv, t);
      if (right_search) {
        // Lanes d0 + l go to right pixels x - dmin - d0 - l: a reversed block of 16 entries.
        const int d0 = j * kLanes;
        std::uint16_t* rc = cost_r + (off + x - dmin - d0 - (kLanes - 1));
        std::uint16_t* rd = disp_r + (off + x - dmin - d0 - (kLanes - 1));
        const V16 tr = __builtin_shufflevector(t, t, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
        const V16 rcv = load16(rc);
        const V16 better = tr < rcv;  // strict: the smallest d wins ties
        store16(rc, vmin(rcv, tr));
        store16(rd, better ? rev_lane + splat(static_cast<std::uint16_t>(d0)) : load16(rd));
      }
    }
    const std::uint16_t mn = hmin(mv);
    int k = 0;
    while (total(k) != mn) ++k;
    best[x] = -1;
    dl[x] = inf;
    if (uniqueness > 0) {
      std::uint16_t second = 0xFFFF;
      for (int d = 0; d < k - 1; ++d) second = std::min(second, total(d));
      for (int d = k + 2; d < dn; ++d) second = std::min(second, total(d));
      if (static_cast<int>(second) * 100 < static_cast<int>(mn) * (100 + uniqueness)) continue;
    }
    float sub = 0.0f;
    if (k > 0 && k < dn - 1) {
      const int lo = total(k - 1);
      const int hi = total(k + 1);
      const int den = lo - 2 * static_cast<int>(mn) + hi;
      if (den > 0) sub = std::clamp(0.5f * static_cast<float>(lo - hi) / static_cast<float>(den), -0.5f, 0.5f);
    }
    dl[x] = static_cast<float>(k + dmin) + sub;
    best[x] = k;
    const int xr = x - k - dmin;
    if (!right_search && xr >= 0 && mn < cost_r[off + xr]) {
      cost_r[off + xr] = mn;
      disp_r[off + xr] = static_cast<std::uint16_t>(k);
    }
  }
  if (lr_max_diff < 0) return;
  for (int x = 0; x < w; ++x) {
    if (best[x] < 0) continue;
    const int xr = x - best[x] - dmin;
    const int dr = xr < 0 ? -1 : (disp_r[off + xr] == 0xFFFF ? -1 : static_cast<int>(disp_r[off + xr]));
    if (dr < 0 || std::abs(dr - best[x]) > lr_max_diff) dl[x] = inf;
  }
}

NAV4D_INLINE void sort2(float& a, float& b) {
  const float lo = a < b ? a : b;
  const float hi = a < b ? b : a;
  a = lo;
  b = hi;
}

/// Median of nine by a 19-exchange network (Paeth's median-of-9); the values end partly sorted.
NAV4D_INLINE float median9(float p0, float p1, float p2, float p3, float p4, float p5, float p6, float p7,
                           float p8) {
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p1); sort2(p3, p4); sort2(p6, p7);
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p3); sort2(p5, p8); sort2(p4, p7);
  sort2(p3, p6); sort2(p1, p4); sort2(p2, p5);
  sort2(p4, p7); sort2(p4, p2); sort2(p6, p4);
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
void median3_valid(cv::Mat& disp, int threads) {
  const int w = disp.cols;
  const int h = disp.rows;
  cv::Mat pad(h + 2, w + 2, CV_32F);
  parallel_chunks(h, threads, [&](int r_start, int r_end) {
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
  parallel_chunks(h, threads, [&](int r_start, int r_end) {
    for (int y = r_start; y < r_end; ++y) {
      median3_row(pad.ptr<float>(y), pad.ptr<float>(y + 1), pad.ptr<float>(y + 2), w, disp.ptr<float>(y));
    }
  });
}

/// Census bits of one row: for each window offset (row-major, centre skipped) one bit, set where
/// the neighbour is darker than the centre. `rows` points at the kCensusH padded rows around y.
NAV4D_CLONES
void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* __restrict out) {
  for (int x = 0; x < w; ++x) out[x] = 0;
  const std::uint8_t* center = rows[kCensusH / 2] + kCensusW / 2;
  for (int dy = 0; dy < kCensusH; ++dy) {
    for (int dx = 0; dx < kCensusW; ++dx) {
      if (dy == kCensusH / 2 && dx == kCensusW / 2) continue;
      const std::uint8_t* nb = rows[dy] + dx;
      for (int x = 0; x < w; ++x) out[x] = (out[x] << 1) | static_cast<std::uint64_t>(nb[x] < center[x]);
    }
  }
}

/// Census transform with a 9x7 window on a border-replicated gray image.
void census(const cv::Mat& gray, std::vector<std::uint64_t>& out, int threads) {
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, kCensusH / 2, kCensusH / 2, kCensusW / 2, kCensusW / 2,
                     cv::BORDER_REPLICATE);
  const int w = gray.cols;
  const int h = gray.rows;
  out.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  parallel_chunks(h, threads, [&](int r_start, int r_end) {
    std::array<const std::uint8_t*, kCensusH> rows{};
    for (int y = r_start; y < r_end; ++y) {
      for (int dy = 0; dy < kCensusH; ++dy) rows[static_cast<std::size_t>(dy)] = padded.ptr<std::uint8_t>(y + dy);
      census_row(rows.data(), w, out.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w));
    }
  });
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

struct Dir {
  int dx;
  int dy;
};

/// One sweep (forward: top-down, left-right; backward: the reverse) aggregating `dirs` (at most
/// 4) into `s`. Per pixel and vector of 16 disparities, every direction's step
///   L[d] = C[d] + min(Lp[d], Lp[d-1] + P1, Lp[d+1] + P1, min Lp + P2) - min Lp
/// is computed and the directions' sum stored once. Pixels are dp (padded) entries apart; each
/// direction's L rows keep kLanes entries of kPad on either side, and lanes d >= dn hold kPad.
template <std::size_t nd>
NAV4D_INLINE void sweep_n(const std::uint8_t* cost, std::uint16_t* s, const cv::Mat& gray, int w, int h, int dn,
                          int dp, const std::vector<Dir>& dirs, bool forward, const SgmSettings& st) {
  const std::size_t stride = static_cast<std::size_t>(dp + 2 * kLanes);
  const std::size_t row_len = static_cast<std::size_t>(w) * stride;
  std::vector<std::uint16_t> prev(nd * row_len, kPad), cur(nd * row_len, kPad);
  std::vector<std::uint16_t> prev_min(nd * static_cast<std::size_t>(w), 0), cur_min(nd * static_cast<std::size_t>(w), 0);
  std::vector<std::uint16_t> zero_row(stride, kPad);
  std::fill(zero_row.begin() + kLanes, zero_row.begin() + kLanes + dn, std::uint16_t{0});
  const int chunks = dp / kLanes;
  V16 pad_mask{};  // kPad in the lanes of the last vector beyond the disparity range
  for (int l = 0; l < kLanes; ++l) {
    if ((chunks - 1) * kLanes + l >= dn) pad_mask[l] = kPad;
  }
  const V16 p1v = splat(static_cast<std::uint16_t>(st.p1));
  // P2 for every intensity step between a pixel and its predecessor: P2 / (1 + step / 8), at
  // least P1 + 1 (adaptive), or P2 everywhere.
  std::array<std::uint16_t, 256> p2_of_step{};
  for (int step = 0; step < 256; ++step) {
    p2_of_step[static_cast<std::size_t>(step)] = static_cast<std::uint16_t>(
        st.adaptive_p2 ? std::max(st.p1 + 1, st.p2 * 8 / (8 + step)) : st.p2);
  }
  for (int yi = 0; yi < h; ++yi) {
    const int y = forward ? yi : h - 1 - yi;
    const std::uint8_t* grow = gray.ptr<std::uint8_t>(y);
    for (int xi = 0; xi < w; ++xi) {
      const int x = forward ? xi : w - 1 - xi;
      const std::size_t cell = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const std::uint8_t* c = cost + cell * static_cast<std::size_t>(dp);
      std::uint16_t* sp = s + cell * static_cast<std::size_t>(dp);
      std::array<const std::uint16_t*, nd> lp{};
      std::array<std::uint16_t*, nd> lo{};
      std::array<std::uint16_t, nd> min_lp{};
      std::array<std::uint16_t, nd> jump{};
      for (std::size_t k = 0; k < nd; ++k) {
        // The predecessor along the path, in sweep order.
        const int px = x - (forward ? dirs[k].dx : -dirs[k].dx);
        const int py = y - (forward ? dirs[k].dy : -dirs[k].dy);
        const bool inside = px >= 0 && px < w && py >= 0 && py < h;
        std::uint16_t m = 0;
        if (!inside) {
          lp[k] = zero_row.data() + kLanes;
        } else {
          const auto& rows = dirs[k].dy == 0 ? cur : prev;  // horizontal: this row, else the previous
          const auto& mins = dirs[k].dy == 0 ? cur_min : prev_min;
          lp[k] = rows.data() + k * row_len + static_cast<std::size_t>(px) * stride + kLanes;
          m = mins[k * static_cast<std::size_t>(w) + static_cast<std::size_t>(px)];
        }
        std::uint16_t p2 = p2_of_step[0];
        if (inside) {
          p2 = p2_of_step[static_cast<std::size_t>(
              std::abs(static_cast<int>(grow[x]) - static_cast<int>(gray.ptr<std::uint8_t>(py)[px])))];
        }
        lo[k] = cur.data() + k * row_len + static_cast<std::size_t>(x) * stride + kLanes;
        min_lp[k] = m;
        jump[k] = static_cast<std::uint16_t>(m + p2);
      }
      // Direction by direction: each direction's chain (this pixel's L needs the previous one's
      // minimum) overlaps with the next direction's independent work.
      for (std::size_t k = 0; k < nd; ++k) {
        const V16 jv = splat(jump[k]);
        const V16 mv = splat(min_lp[k]);
        V16 m = splat(0xFFFF);
        // Lp[d-1] and Lp[d+1] by lane shifts of whole, same-offset vectors (the one before, this
        // one, the one after; the pads hold kPad): loads that straddle two stores of the previous
        // pixel would wait for those stores instead of being forwarded from them.
        V16 before = load16(lp[k] - kLanes);
        V16 here = load16(lp[k]);
        for (int j = 0; j < chunks; ++j) {
          const std::size_t o = static_cast<std::size_t>(j * kLanes);
          const V16 after = load16(lp[k] + o + kLanes);
          const V16 left = __builtin_shufflevector(before, here, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27,
                                                   28, 29, 30);
          const V16 right = __builtin_shufflevector(here, after, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15,
                                                    16);
          V16 v = vmin(vmin(here, left + p1v), vmin(right + p1v, jv));
          before = here;
          here = after;
          v = v - mv + load_cost16(c + o);
          if (j == chunks - 1) v = vmax(v, pad_mask);
          store16(lo[k] + o, v);
          m = vmin(m, v);
          store16(sp + o, k == 0 ? v : load16(sp + o) + v);
        }
        cur_min[k * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = hmin(m);
      }
    }
    std::swap(prev, cur);
    std::swap(prev_min, cur_min);
  }
}

NAV4D_CLONES
void sweep(const std::uint8_t* cost, std::uint16_t* s, const cv::Mat& gray, int w, int h, int dn, int dp,
           const std::vector<Dir>& dirs, bool forward, const SgmSettings& st) {
  if (dirs.size() == 4) {
    sweep_n<4>(cost, s, gray, w, h, dn, dp, dirs, forward, st);
  } else {
    sweep_n<2>(cost, s, gray, w, h, dn, dp, dirs, forward, st);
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
                          std::to_string(min_disparity + num_disparities) +
                          " must be narrower than the image width " + std::to_string(size.width));
  }
  if (paths != 4 && paths != 8) throw InvalidArgument("paths = " + std::to_string(paths) + " must be 4 or 8");
  if (p1 < 0 || p2 <= p1 || p2 > 1000) {
    throw InvalidArgument("penalties must satisfy 0 <= P1 < P2 <= 1000; got P1 = " + std::to_string(p1) +
                          ", P2 = " + std::to_string(p2));
  }
  if (median != 0 && median != 3 && median != 5) {
    throw InvalidArgument("median = " + std::to_string(median) + " must be 0, 3 or 5");
  }
  if (threads < 1 || threads > 64) throw InvalidArgument("threads = " + std::to_string(threads) + " must be in [1, 64]");
  if (uniqueness_percent < 0 || uniqueness_percent > 100) {
    throw InvalidArgument("uniqueness_percent must be in [0, 100]");
  }
}

SgmMatcher::SgmMatcher(SgmSettings settings) : s_(settings) {}

bool SgmMatcher::uses_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

DisparityResult SgmMatcher::match(const cv::Mat& left, const cv::Mat& right) {
  if (left.empty() || right.empty()) throw InvalidArgument("stereo images must not be empty");
  if (left.size() != right.size()) {
    throw InvalidArgument("left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " but right image is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  }
  if (left.channels() != right.channels()) {
    throw InvalidArgument("left and right images have different channel counts (" +
                          std::to_string(left.channels()) + " vs " + std::to_string(right.channels()) + ")");
  }
  s_.validate(left.size());
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t0 = Clock::now();
  const cv::Mat gl = to_gray(left);
  const cv::Mat gr = to_gray(right);
  const int w = gl.cols;
  const int h = gl.rows;
  const int dn = s_.num_disparities;
  const int dmin = s_.min_disparity;
  const std::size_t cells = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const int dp = padded_disparities(dn);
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
  census(gl, census_l_, s_.threads);
  census(gr, census_r_, s_.threads);
  // Matching cost: Hamming distance of census codes; left x matches right x - d.
  parallel_chunks(h, s_.threads, [&](int r_start, int r_end) {
    std::vector<std::uint64_t> rev(static_cast<std::size_t>(w + dmin + dp));
    for (int y = r_start; y < r_end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      cost_row(census_l_.data() + row, census_r_.data() + row, w, dp, dmin, rev.data(),
               cost_.get() + row * static_cast<std::size_t>(dp));
    }
  });
  const auto t1 = Clock::now();
  std::vector<Dir> fwd = {{1, 0}, {0, 1}};
  if (s_.paths == 8) {
    fwd.push_back({1, 1});
    fwd.push_back({-1, 1});
  }
  // Backward sweep mirrors the directions.
  const std::vector<Dir>& bwd = fwd;
  if (s_.threads >= 2) {
    std::thread tb([&] { sweep(cost_.get(), sum_b_.get(), gl, w, h, dn, dp, bwd, false, s_); });
    sweep(cost_.get(), sum_a_.get(), gl, w, h, dn, dp, fwd, true, s_);
    tb.join();
  } else {
    sweep(cost_.get(), sum_a_.get(), gl, w, h, dn, dp, fwd, true, s_);
    sweep(cost_.get(), sum_b_.get(), gl, w, h, dn, dp, bwd, false, s_);
  }
  const auto t2 = Clock::now();
  // Winner takes all, subpixel parabola, uniqueness, left-right check.
  cv::Mat disp(h, w, CV_32F);
  const float inf = std::numeric_limits<float>::infinity();
  parallel_chunks(h, s_.threads, [&](int r_start, int r_end) {
    std::vector<int> best(static_cast<std::size_t>(w));
    std::vector<std::uint16_t> cost_r(static_cast<std::size_t>(w + 2 * dp + dmin));
    std::vector<std::uint16_t> disp_r(static_cast<std::size_t>(w + 2 * dp + dmin));
    const bool search = s_.right_view == RightView::kSearch;
    for (int y = r_start; y < r_end; ++y) {
      const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * static_cast<std::size_t>(dp);
      select_row(sum_a_.get() + base, sum_b_.get() + base, w, dn, dp, dmin, s_.uniqueness_percent, s_.lr_max_diff,
                 search, disp.ptr<float>(y), best.data(), cost_r.data(), disp_r.data());
    }
  });
  const auto t3 = Clock::now();
  if (s_.median == 3) {
    median3_valid(disp, s_.threads);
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
  out.disparity = disp;
  out.valid_share = static_cast<double>(cv::countNonZero(disp != inf)) / static_cast<double>(cells);
  out.cost_ms = ms(t0, t1);
  out.aggregate_ms = ms(t1, t2);
  out.select_ms = ms(t2, t3);
  out.filter_ms = ms(t3, t4);
  out.compute_ms = ms(t0, t4);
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
