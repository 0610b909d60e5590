/// @file
/// @brief What the picture files share, private to viz: a picture's bookkeeping and the figures
/// printed on it.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>

#include "nav4d/viz/pictures.hpp"

namespace nav4d::viz::detail {

/// A picture's bookkeeping: file, title and size.
inline Picture picture(const std::filesystem::path& file, const std::string& title, int width, int height) {
  Picture pic;
  pic.file = file;
  pic.title = title;
  pic.width = width;
  pic.height = height;
  return pic;
}

/// A number with `prec` significant digits.
inline std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

}  // namespace nav4d::viz::detail
