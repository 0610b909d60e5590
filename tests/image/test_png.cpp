/// @file
/// @brief The PNG codec against OpenCV's (an independent decoder and encoder on the same files):
/// round trips of every type, every PNG of the shared datasets decoded as cv::imread decodes it,
/// and damaged files refused with the file named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "nav4d/core/error.hpp"
#include "nav4d/image/png.hpp"
#include "support/data_dir.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::image {
namespace {

namespace fs = std::filesystem;

cv::Mat random_image(int type, int rows, int cols, int seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

std::vector<std::uint8_t> opencv_png(const cv::Mat& m) {
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".png", m, out));
  return out;
}

TEST(Png, EveryTypeRoundTripsAndOpenCvReadsWhatItWrites) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    SCOPED_TRACE(type);
    const cv::Mat m = random_image(type, 37, 53, type);
    for (const PngFilter filter : {PngFilter::kSub, PngFilter::kNone}) {
      const auto bytes = encode_png(m, filter);
      EXPECT_TRUE(same(decode_png(bytes, PngPixels::kAsStored, "m.png"), m));
      EXPECT_TRUE(same(cv::imdecode(bytes, cv::IMREAD_UNCHANGED), m));
    }
  }
}

TEST(Png, WhatOpenCvWritesDecodesAsOpenCvDecodesIt) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    SCOPED_TRACE(type);
    const auto bytes = opencv_png(random_image(type, 41, 29, 7 + type));
    EXPECT_TRUE(same(decode_png(bytes, PngPixels::kAsStored, "m.png"), cv::imdecode(bytes, cv::IMREAD_UNCHANGED)));
    EXPECT_TRUE(same(decode_png(bytes, PngPixels::kBgr8, "m.png"), cv::imdecode(bytes, cv::IMREAD_COLOR)));
    EXPECT_TRUE(same(decode_png(bytes, PngPixels::kGray8, "m.png"), cv::imdecode(bytes, cv::IMREAD_GRAYSCALE)));
    EXPECT_TRUE(same(decode_png(bytes, PngPixels::kGrayAnyDepth, "m.png"),
                     cv::imdecode(bytes, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH)));
  }
}

TEST(Png, SixteenBitsAreCutToTheirHighByteOrKept) {
  cv::Mat m(2, 3, CV_16UC1);
  for (int i = 0; i < 6; ++i) m.at<std::uint16_t>(i / 3, i % 3) = static_cast<std::uint16_t>(0x0101 * 40 * i + 7);
  const auto bytes = encode_png(m);
  const cv::Mat eight = decode_png(bytes, PngPixels::kGray8, "d.png");
  ASSERT_EQ(eight.type(), CV_8UC1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(eight.at<std::uint8_t>(i / 3, i % 3), m.at<std::uint16_t>(i / 3, i % 3) >> 8);
  EXPECT_TRUE(same(decode_png(bytes, PngPixels::kGrayAnyDepth, "d.png"), m));
}

// Every PNG of the shared datasets (palettes of 1, 2, 4 and 8 bits, grey, RGB, RGBA): as
// cv::imread decodes it in each of its modes.
TEST(Png, EverySharedDatasetPngDecodesAsOpenCvDoesIt) {
  const fs::path root = test::data_dir();
  NAV4D_REQUIRE_DATASET(root);
  std::vector<fs::path> files;
  std::size_t camera_frames = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().extension() != ".png") continue;
    if (e.path().string().find("/cam") != std::string::npos && ++camera_frames > 4) continue;  // 260 alike
    files.push_back(e.path());
  }
  if (files.empty()) GTEST_SKIP() << "no PNG below " << root;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    EXPECT_TRUE(same(read_png(f, PngPixels::kBgr8), cv::imread(f.string(), cv::IMREAD_COLOR)));
    EXPECT_TRUE(same(read_png(f, PngPixels::kGray8), cv::imread(f.string(), cv::IMREAD_GRAYSCALE)));
    EXPECT_TRUE(same(read_png(f, PngPixels::kAsStored), cv::imread(f.string(), cv::IMREAD_UNCHANGED)));
  }
}

TEST(Png, WriteIsAtomicAndRefusesTypesPngCannotHold) {
  const auto d = test::fresh_dir();
  const cv::Mat m = random_image(CV_8UC3, 8, 9, 3);
  write_png(d / "a.png", m);
  EXPECT_TRUE(same(read_png(d / "a.png", PngPixels::kBgr8), m));
  EXPECT_THROW(write_png(d / "b.png", cv::Mat(4, 4, CV_32F, cv::Scalar(1))), IoError);
  EXPECT_FALSE(fs::exists(d / "b.png"));
  EXPECT_THROW((void)encode_png(cv::Mat(4, 4, CV_8UC2)), InvalidArgument);
  EXPECT_THROW((void)encode_png(cv::Mat()), InvalidArgument);
}

/// A PNG's bytes with its IHDR width and height replaced (and the chunk's CRC made right again).
std::vector<std::uint8_t> with_size(std::vector<std::uint8_t> png, std::uint32_t w, std::uint32_t h) {
  const auto put = [&](std::size_t at, std::uint32_t v) {
    for (std::size_t k = 0; k < 4; ++k) png[at + k] = static_cast<std::uint8_t>(v >> (24 - 8 * k));
  };
  put(16, w);  // signature 8, length 4, "IHDR" 4
  put(20, h);
  const uLong crc = crc32(0L, png.data() + 12, 17);  // type and the 13 data bytes
  put(29, static_cast<std::uint32_t>(crc));
  return png;
}

TEST(Png, DamagedFilesAreRefusedWithTheFileNamed) {
  const auto d = test::fresh_dir();
  const auto good = encode_png(random_image(CV_8UC1, 16, 16, 1));
  const auto refused = [](const std::string& part) {
    return ::testing::ThrowsMessage<IoError>(
        ::testing::AllOf(::testing::HasSubstr("'x.png'"), ::testing::HasSubstr(part)));
  };
  const std::vector<std::uint8_t> not_png = {'B', 'M', 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_THAT([&] { (void)decode_png(not_png, PngPixels::kGray8, "x.png"); }, refused("not a PNG file"));
  const std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  EXPECT_THAT([&] { (void)decode_png(cut, PngPixels::kGray8, "x.png"); }, refused("cannot decode"));
  auto flipped = good;
  flipped[40] ^= 0x55;  // inside the IDAT chunk: its CRC no longer matches
  EXPECT_THAT([&] { (void)decode_png(flipped, PngPixels::kGray8, "x.png"); }, refused("cannot decode"));
  // A header claiming more pixels than the file can hold, or than nav4d decodes: refused before
  // anything is allocated.
  EXPECT_THAT([&] { (void)decode_png(with_size(good, 4096, 4096), PngPixels::kGray8, "x.png"); }, refused("can hold"));
  EXPECT_THAT([&] { (void)decode_png(with_size(good, 1U << 19, 1U << 12), PngPixels::kGray8, "x.png"); },
              refused("more than"));
  EXPECT_THAT([&] { (void)read_png(d / "none.png", PngPixels::kGray8, "mask"); },
              ::testing::ThrowsMessage<IoError>(::testing::HasSubstr("mask '" + (d / "none.png").string())));
  EXPECT_THAT([&] { (void)read_png(d, PngPixels::kGray8, "mask"); },
              ::testing::ThrowsMessage<IoError>(::testing::HasSubstr("is a directory")));
}

}  // namespace
}  // namespace nav4d::image
