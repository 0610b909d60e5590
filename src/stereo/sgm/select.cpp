/// @file
/// @brief The selection of a row from the two sweeps' sums.
#include "select.hpp"

#include "simd.hpp"

namespace nav4d::stereo::detail {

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

}  // namespace nav4d::stereo::detail
