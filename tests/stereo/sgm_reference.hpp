/// @file
/// @brief A plain, unoptimised semi-global matcher written straight from Hirschmüller's
/// definitions (census 9x7, 8 paths, winner-take-all with parabola, uniqueness, left-right check),
/// the oracle that the vectorised SgmMatcher must reproduce exactly (median and speckle filters
/// off); its stages (census, cost, selection of a row) are the definitions the stage tests
/// (test_sgm_stages.cpp) hold the private kernels to. With
/// `bases` (CV_16S), pixel p searches only the disparity indices [bases(p), bases(p) + s.band):
/// the others do not exist for it (no cost, no path value, never a winner), and with
/// s.reject_band_edges a winner on an edge of the band that is not an end of the range is invalid;
/// with s.reject_range_ends, so is one on the range's last disparity (or first, when dmin > 0).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/stereo/sgm_matcher.hpp"

namespace nav4d::test {

/// Census codes of a gray image, row-major: one bit per pixel of the 9x7 window (row-major, centre
/// skipped, the first in bit 61), set where darker than the centre; the border replicated.
inline std::vector<std::uint64_t> reference_census(const cv::Mat& g) {
  const int w = g.cols, h = g.rows;
  const auto px = [&](int x, int y) {
    return static_cast<int>(g.at<std::uint8_t>(std::clamp(y, 0, h - 1), std::clamp(x, 0, w - 1)));
  };
  std::vector<std::uint64_t> c(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint64_t code = 0;
      for (int dy = -3; dy <= 3; ++dy) {
        for (int dx = -4; dx <= 4; ++dx) {
          if (dx == 0 && dy == 0) continue;
          code = (code << 1) | static_cast<std::uint64_t>(px(x + dx, y + dy) < px(x, y));
        }
      }
      c[static_cast<std::size_t>(y * w + x)] = code;
    }
  }
  return c;
}

/// The matching cost of left pixel (x, y) at disparity `disparity`: the Hamming distance of its
/// census code to that of right pixel x - disparity, the first column where that is left of the
/// image (its border).
inline int reference_hamming(const std::vector<std::uint64_t>& cl, const std::vector<std::uint64_t>& cr, int w, int x,
                             int y, int disparity) {
  const int xr = std::max(x - disparity, 0);
  return std::popcount(cl[static_cast<std::size_t>(y * w + x)] ^ cr[static_cast<std::size_t>(y * w + xr)]);
}

/// The selection of one row from its summed path costs `total(x, d)` of the disparity indices d
/// (relative to s.min_disparity) that pixel x searches (`searched(x, d)`, false outside the
/// range): the first minimum wins; it is invalid at an end of the range (s.reject_range_ends), on
/// an edge of its band that is not an end of the range (`bases`, the row's band starts, with
/// s.reject_band_edges), or where a disparity more than 1 away costs less than (100 +
/// s.uniqueness_percent) % of it; the parabola through its neighbours (both searched) moves it by
/// at most half a pixel; the right view (s.right_view) and the left-right check (s.lr_max_diff)
/// as in the paper or StereoSGBM. `out` takes the row's w disparities (invalid = inf).
template <class Total, class Searched>
void reference_select_row(const stereo::SgmSettings& s, int w, const Total& total, const Searched& searched,
                          const std::int16_t* bases, float* out) {
  const int dn = s.num_disparities, dmin = s.min_disparity;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<int> best(static_cast<std::size_t>(w), -1),
      cost_r(static_cast<std::size_t>(w), std::numeric_limits<int>::max()), disp_r(static_cast<std::size_t>(w), -1);
  for (int x = 0; x < w; ++x) {
    out[x] = inf;
    int k = -1;
    for (int d = 0; d < dn; ++d) {
      if (searched(x, d) && (k < 0 || total(x, d) < total(x, k))) k = d;
    }
    const int mn = total(x, k);
    if (s.reject_range_ends && (k == dn - 1 || (dmin > 0 && k == 0))) continue;  // stays invalid
    if (bases != nullptr && s.reject_band_edges) {
      const int b = bases[x];
      if ((k == b && b > 0) || (k == b + s.band - 1 && b + s.band < dn)) continue;  // stays invalid
    }
    if (s.uniqueness_percent > 0) {
      bool unique = true;
      for (int d = 0; d < dn; ++d) {
        if (searched(x, d) && std::abs(d - k) > 1 && total(x, d) * 100 < mn * (100 + s.uniqueness_percent)) {
          unique = false;
        }
      }
      if (!unique) continue;  // stays invalid
    }
    float sub = 0.0f;
    if (searched(x, k - 1) && searched(x, k + 1)) {
      const int lo = total(x, k - 1), hi = total(x, k + 1);
      const int den = lo - 2 * mn + hi;
      if (den > 0) sub = std::clamp(0.5f * static_cast<float>(lo - hi) / static_cast<float>(den), -0.5f, 0.5f);
    }
    out[x] = static_cast<float>(k + dmin) + sub;
    best[static_cast<std::size_t>(x)] = k;
    const int xr = x - k - dmin;
    if (s.right_view == stereo::RightView::kFromLeft && xr >= 0 && mn < cost_r[static_cast<std::size_t>(xr)]) {
      cost_r[static_cast<std::size_t>(xr)] = mn;
      disp_r[static_cast<std::size_t>(xr)] = k;
    }
  }
  if (s.right_view == stereo::RightView::kSearch) {
    for (int xr = 0; xr < w; ++xr) {
      for (int d = 0; d < dn && xr + d + dmin < w; ++d) {
        if (!searched(xr + d + dmin, d)) continue;
        const int v = total(xr + d + dmin, d);
        if (v < cost_r[static_cast<std::size_t>(xr)]) {
          cost_r[static_cast<std::size_t>(xr)] = v;
          disp_r[static_cast<std::size_t>(xr)] = d;
        }
      }
    }
  }
  if (s.lr_max_diff < 0) return;
  for (int x = 0; x < w; ++x) {
    const int k = best[static_cast<std::size_t>(x)];
    if (k < 0) continue;
    const int xr = x - k - dmin;
    if (xr < 0 || disp_r[static_cast<std::size_t>(xr)] < 0 ||
        std::abs(disp_r[static_cast<std::size_t>(xr)] - k) > s.lr_max_diff) {
      out[x] = inf;
    }
  }
}

inline cv::Mat reference_sgm(const cv::Mat& left, const cv::Mat& right, const stereo::SgmSettings& s,
                             const cv::Mat* bases = nullptr) {
  const int w = left.cols, h = left.rows, dn = s.num_disparities, dmin = s.min_disparity;
  const auto searched = [&](int x, int y, int d) {
    if (bases == nullptr) return d >= 0 && d < dn;
    const int b = bases->at<std::int16_t>(y, x);
    return d >= b && d < b + s.band;
  };
  const auto px = [](const cv::Mat& g, int x, int y) {
    return static_cast<int>(g.at<std::uint8_t>(std::clamp(y, 0, g.rows - 1), std::clamp(x, 0, g.cols - 1)));
  };
  const auto cl = reference_census(left), cr = reference_census(right);
  const auto at = [&](int x, int y, int d) { return static_cast<std::size_t>((y * w + x) * dn + d); };
  std::vector<int> cost(static_cast<std::size_t>(w * h * dn)), sum(cost.size(), 0), l(cost.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int d = 0; d < dn; ++d) {
        cost[at(x, y, d)] = reference_hamming(cl, cr, w, x, y, d + dmin);
      }
    }
  }
  // Paths: the predecessor of p is p - r.
  std::vector<std::array<int, 2>> dirs = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  if (s.paths == 8) dirs.insert(dirs.end(), {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}});
  for (const auto& r : dirs) {
    const int ys = r[1] >= 0 ? 0 : h - 1, ye = r[1] >= 0 ? h : -1, yi = r[1] >= 0 ? 1 : -1;
    const int xs = r[0] >= 0 ? 0 : w - 1, xe = r[0] >= 0 ? w : -1, xi = r[0] >= 0 ? 1 : -1;
    for (int y = ys; y != ye; y += yi) {
      for (int x = xs; x != xe; x += xi) {
        const int qx = x - r[0], qy = y - r[1];
        const bool inside = qx >= 0 && qx < w && qy >= 0 && qy < h;
        int min_q = 0;
        if (inside) {
          min_q = std::numeric_limits<int>::max();
          for (int d = 0; d < dn; ++d) {
            if (searched(qx, qy, d)) min_q = std::min(min_q, l[at(qx, qy, d)]);
          }
        }
        const int p2 = !inside || !s.adaptive_p2
                           ? s.p2
                           : std::max(s.p1 + 1, s.p2 * 8 / (8 + std::abs(px(left, x, y) - px(left, qx, qy))));
        for (int d = 0; d < dn; ++d) {
          if (!searched(x, y, d)) continue;
          int best = min_q + p2;
          if (inside) {
            if (searched(qx, qy, d)) best = std::min(best, l[at(qx, qy, d)]);
            if (searched(qx, qy, d - 1)) best = std::min(best, l[at(qx, qy, d - 1)] + s.p1);
            if (searched(qx, qy, d + 1)) best = std::min(best, l[at(qx, qy, d + 1)] + s.p1);
          } else {
            best = 0;
          }
          l[at(x, y, d)] = cost[at(x, y, d)] + best - min_q;
          sum[at(x, y, d)] += l[at(x, y, d)];
        }
      }
    }
  }
  cv::Mat disp(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    reference_select_row(
        s, w, [&](int x, int d) { return sum[at(x, y, d)]; }, [&](int x, int d) { return searched(x, y, d); },
        bases != nullptr ? bases->ptr<std::int16_t>(y) : nullptr, disp.ptr<float>(y));
  }
  return disp;
}

}  // namespace nav4d::test
