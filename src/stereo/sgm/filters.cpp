/// @file
/// @brief The 3x3 median over valid pixels (a median-of-9 network) and the fill of invalid pixels.
#include "filters.hpp"

#include "nav4d/core/parallel.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "simd.hpp"

namespace nav4d::stereo::detail {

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

}  // namespace nav4d::stereo::detail

namespace nav4d::stereo {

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
