/// @file
/// @brief The aggregation sweeps: P2 per pixel, the general sweep, the register-held band sweeps.
#include "aggregate.hpp"

#include <span>

#include "simd.hpp"

namespace nav4d::stereo::detail {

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

}  // namespace nav4d::stereo::detail
