/// @file
/// @brief Census codes of a row (9x7 window, 62 bits), the padded image they read, the pyramid.
#include "census.hpp"

#include <opencv2/imgproc.hpp>

#include "nav4d/core/parallel.hpp"

namespace nav4d::stereo::detail {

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

void gray_row(const std::uint8_t* bgr, int channels, int w, std::uint8_t* out) {
  constexpr int kB = 3735, kG = 19235, kR = 9798, kShift = 15;  // the weights 0.114, 0.587, 0.299 in 2^-15
  const auto c = static_cast<std::size_t>(channels);
  for (std::size_t x = 0; x < static_cast<std::size_t>(w); ++x) {
    const std::uint8_t* p = bgr + c * x;
    out[x] = static_cast<std::uint8_t>((kB * p[0] + kG * p[1] + kR * p[2] + (1 << (kShift - 1))) >> kShift);
  }
}

cv::Mat to_gray(const cv::Mat& img, WorkerPool& pool) {
  if (img.depth() == CV_8U && (img.channels() == 3 || img.channels() == 4)) {
    cv::Mat g(img.rows, img.cols, CV_8U);
    pool.chunks(img.rows, [&](int r_start, int r_end) {
      for (int y = r_start; y < r_end; ++y) {
        gray_row(img.ptr<std::uint8_t>(y), img.channels(), img.cols, g.ptr<std::uint8_t>(y));
      }
    });
    return g;
  }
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

}  // namespace nav4d::stereo::detail
