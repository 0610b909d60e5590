/// @file
/// @brief Private: NumPy .npy arrays of float64 (format 1.0-3.0, C or Fortran order).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace nav4d::io::detail {

/// A 1-D or 2-D float64 array, row-major whatever the file's order.
struct NpyArray {
  std::size_t rows = 0;
  std::size_t cols = 1;  ///< 1 for a 1-D array
  std::vector<double> data;
  [[nodiscard]] double at(std::size_t r, std::size_t c) const { return data[r * cols + c]; }
};

/// Parses an .npy image (the file's bytes); `name` is used in errors. Throws ParseError naming
/// the header field for anything but little-endian float64 ('<f8') of one or two dimensions, a
/// malformed header or a size that does not match the shape.
[[nodiscard]] NpyArray parse_npy(const std::string& bytes, const std::string& name);
/// Reads and parses a file (IoError if it cannot be read).
[[nodiscard]] NpyArray read_npy(const std::filesystem::path& file);

}  // namespace nav4d::io::detail
