/// @file
/// @brief Geoid heights from a grid file: the undulation N of a geoid model (EGM96 in Debian's
/// proj-data, /usr/share/proj/egm96_15.gtx) over WGS84, so that a height above the geoid (what
/// maps call altitude above sea level) is H = h - N for an ellipsoidal height h.
#pragma once

#include <filesystem>
#include <vector>

namespace nav4d::geo {

/// A geoid grid in the GTX format of NOAA's VDatum and PROJ: a 40-byte big-endian header
/// (lower-left latitude and longitude, latitude and longitude spacing in degrees as doubles; rows
/// and columns as 32-bit integers), then rows x columns big-endian floats from the south-west
/// corner, row by row northwards; -88.8888 marks a cell without a value.
class GeoidGrid {
 public:
  /// Reads a GTX file. Throws IoError when it cannot be read and ParseError naming the file and the
  /// header field when the header is not a grid (spacing <= 0, latitudes beyond +-90, a size that
  /// is not 40 + 4 rows columns bytes) or a value is not finite.
  [[nodiscard]] static GeoidGrid read_gtx(const std::filesystem::path& file);

  /// N in metres at a latitude and longitude (degrees; any longitude, wrapped), bilinear between
  /// the four grid points around it. Throws InvalidArgument outside the grid or where a
  /// neighbouring point has no value.
  [[nodiscard]] double undulation_m(double lat_deg, double lon_deg) const;

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  double lat0_ = 0, lon0_ = 0, dlat_ = 0, dlon_ = 0;
  int rows_ = 0, cols_ = 0;
  bool wraps_ = false;    ///< the columns go round the Earth (cols x dlon = 360 deg)
  std::vector<float> n_;  ///< rows x cols, south to north; NaN where the file has no value
};

}  // namespace nav4d::geo
