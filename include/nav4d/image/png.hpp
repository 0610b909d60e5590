/// @file
/// @brief PNG files as OpenCV images, on libpng: decode and encode in memory, read and write
/// files (atomically). nav4d reads its images (stereo pairs, camera frames, masks, disparity
/// truth, floor plans) and writes its PNG outputs here rather than through OpenCV's imgcodecs,
/// whose Debian build loads about 120 shared libraries (GDAL, GDCM, codecs) into every process
/// and costs 0.12 s before a command starts.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace nav4d::image {

/// What a decoded PNG becomes. Palette images are expanded through their palette and grey levels
/// of 1, 2 or 4 bits to 8 bits in every mode; colour is in OpenCV's order (BGR).
enum class PngPixels {
  kBgr8,          ///< CV_8UC3: grey replicated, alpha dropped, 16 bits cut to their high byte
  kGray8,         ///< CV_8UC1: colour as 0.299 R + 0.587 G + 0.114 B, alpha dropped, 16 bits cut
  kGrayAnyDepth,  ///< CV_8UC1 or CV_16UC1 as stored, colour converted as kGray8
  kAsStored,      ///< 8 or 16 bits as stored; CV_?C1 (grey), C3 (BGR), C4 (BGRA; grey + alpha and a
                  ///< palette's transparency become BGRA)
};

/// The largest image decoded, in output bytes (1 GiB): a bound on what a damaged or hostile
/// header can make nav4d allocate. A file must also hold at least 1/1100 of its pixels' bytes
/// (deflate cannot compress more than about 1032:1), so a tiny file cannot claim a huge image.
inline constexpr std::size_t kMaxPngBytes = std::size_t{1} << 30;

/// Decodes a PNG held in memory; `name` (a file name) is what errors name. Throws IoError on
/// anything that is not a whole, valid PNG (signature, chunk CRCs, truncation, sizes).
[[nodiscard]] cv::Mat decode_png(std::span<const std::uint8_t> bytes, PngPixels pixels, const std::string& name);

/// Reads and decodes a PNG file; `what` ("left image", "mask") starts the error messages.
/// Throws IoError naming the file when it is missing, unreadable or not a valid PNG.
[[nodiscard]] cv::Mat read_png(const std::filesystem::path& file, PngPixels pixels, const std::string& what = "image");

/// The row filter of an encoded PNG. kSub suits camera images and depth; kNone suits pictures
/// of flat colours (false-colour maps, charts): smaller and faster there (EuRoC MH_01's
/// perception pictures: 20-35 % faster, 10-25 % smaller than with kSub; its camera images 35 %
/// larger).
enum class PngFilter { kSub, kNone };

/// Encodes CV_8UC1, CV_8UC3 (BGR), CV_8UC4 (BGRA) or CV_16UC1 as PNG (zlib level 1: nav4d writes
/// a PNG per frame, and speed matters more than the last 10 % of size).
/// Throws InvalidArgument for any other type or an empty image.
[[nodiscard]] std::vector<std::uint8_t> encode_png(const cv::Mat& image, PngFilter filter = PngFilter::kSub);

/// encode_png written to `file` atomically (temporary name, then rename). Throws IoError naming
/// the file.
void write_png(const std::filesystem::path& file, const cv::Mat& image, PngFilter filter = PngFilter::kSub);

}  // namespace nav4d::image
