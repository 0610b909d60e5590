/// @file
/// @brief The bands of a finer level around a coarser level's disparities.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/parallel.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"

namespace nav4d::stereo {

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

}  // namespace nav4d::stereo
