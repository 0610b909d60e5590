/// @file
/// @brief GTX geoid grids: reading and bilinear interpolation.
#include "nav4d/geo/geoid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::geo {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kHeader = 40;
constexpr float kNoValue = -88.8888f;  // VDatum's and PROJ's mark of a cell without a value

std::uint64_t big_endian(const unsigned char* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

double header_double(const unsigned char* p) { return std::bit_cast<double>(big_endian(p, 8)); }

std::int32_t header_int(const unsigned char* p) {
  return std::bit_cast<std::int32_t>(static_cast<std::uint32_t>(big_endian(p, 4)));
}

}  // namespace

GeoidGrid GeoidGrid::read_gtx(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw IoError("geoid grid '" + file.string() + "' does not exist");
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw IoError("cannot open the geoid grid '" + file.string() + "'");
  const std::streamoff size = in.tellg();
  in.seekg(0);
  const std::string name = file.string();
  if (size < static_cast<std::streamoff>(kHeader)) {
    throw ParseError(name, 0, "header",
                     "a GTX grid starts with a 40-byte header; the file has " + std::to_string(size) + " bytes");
  }
  unsigned char h[kHeader];
  if (!in.read(reinterpret_cast<char*>(h), kHeader)) throw IoError("cannot read the geoid grid '" + name + "'");
  GeoidGrid g;
  g.file_ = file;
  g.lat0_ = header_double(h);
  g.lon0_ = header_double(h + 8);
  g.dlat_ = header_double(h + 16);
  g.dlon_ = header_double(h + 24);
  g.rows_ = header_int(h + 32);
  g.cols_ = header_int(h + 36);
  const auto bad = [&](const std::string& field, const std::string& what) { return ParseError(name, 0, field, what); };
  if (!(g.dlat_ > 0 && g.dlat_ <= 180) || !(g.dlon_ > 0 && g.dlon_ <= 360)) {
    throw bad("spacing", "latitude and longitude spacing must be in (0, 180] and (0, 360] degrees; got " +
                             fmt_num(g.dlat_) + " and " + fmt_num(g.dlon_) + " (not a GTX grid?)");
  }
  if (g.rows_ < 2 || g.cols_ < 2 || g.rows_ > 1'000'000 || g.cols_ > 1'000'000) {
    throw bad("rows/columns", "a grid has 2 to 1000000 rows and columns; got " + std::to_string(g.rows_) + " x " +
                                  std::to_string(g.cols_));
  }
  const double lat_top = g.lat0_ + (g.rows_ - 1) * g.dlat_;
  if (!(g.lat0_ >= -90.0 - 1e-9 && lat_top <= 90.0 + 1e-9) || !std::isfinite(g.lon0_) || std::abs(g.lon0_) > 360) {
    throw bad("lower-left corner", "latitudes " + fmt_num(g.lat0_) + " to " + fmt_num(lat_top) +
                                       " must lie in [-90, 90] and the longitude " + fmt_num(g.lon0_) +
                                       " in [-360, 360] degrees");
  }
  const std::size_t cells = static_cast<std::size_t>(g.rows_) * static_cast<std::size_t>(g.cols_);
  if (static_cast<std::uint64_t>(size) != kHeader + 4 * static_cast<std::uint64_t>(cells)) {
    throw bad("size", "a grid of " + std::to_string(g.rows_) + " x " + std::to_string(g.cols_) + " values is " +
                          std::to_string(kHeader + 4 * cells) + " bytes; the file has " + std::to_string(size) +
                          " (truncated, or not a GTX grid)");
  }
  std::vector<unsigned char> raw(4 * cells);
  if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) {
    throw IoError("cannot read the geoid grid '" + name + "'");
  }
  g.n_.resize(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    const float v = std::bit_cast<float>(static_cast<std::uint32_t>(big_endian(raw.data() + 4 * i, 4)));
    if (!std::isfinite(v)) {
      throw bad("value", "value " + std::to_string(i) + " (row " +
                             std::to_string(i / static_cast<std::size_t>(g.cols_)) + ") is not a finite number");
    }
    g.n_[i] = std::abs(v - kNoValue) < 1e-3f ? std::numeric_limits<float>::quiet_NaN() : v;
  }
  g.wraps_ = std::abs(g.cols_ * g.dlon_ - 360.0) < 1e-6;
  return g;
}

double GeoidGrid::undulation_m(double lat_deg, double lon_deg) const {
  if (!std::isfinite(lat_deg) || !std::isfinite(lon_deg)) {
    throw InvalidArgument("geoid: latitude and longitude must be finite");
  }
  const double fy = (lat_deg - lat0_) / dlat_;
  double lon = lon_deg - lon0_;
  lon -= 360.0 * std::floor(lon / 360.0);  // [0, 360) east of the grid's first column
  const double fx = lon / dlon_;
  const auto outside = [&] {
    return InvalidArgument("geoid: " + fmt_num(lat_deg) + ", " + fmt_num(lon_deg) + " is outside the grid of '" +
                           file_.string() + "'");
  };
  if (fy < -1e-9 || fy > rows_ - 1 + 1e-9) throw outside();
  if (!wraps_ && fx > cols_ - 1 + 1e-9) throw outside();
  const int r0 = std::min(static_cast<int>(std::floor(std::max(fy, 0.0))), rows_ - 2);
  const int c0 = std::min(static_cast<int>(std::floor(fx)), wraps_ ? cols_ - 1 : cols_ - 2);
  const int c1 = wraps_ ? (c0 + 1) % cols_ : c0 + 1;
  const double ty = std::clamp(fy - r0, 0.0, 1.0), tx = std::clamp(fx - c0, 0.0, 1.0);
  const auto at = [&](int r, int c) {
    return static_cast<double>(
        n_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) + static_cast<std::size_t>(c)]);
  };
  const double v =
      (1 - ty) * ((1 - tx) * at(r0, c0) + tx * at(r0, c1)) + ty * ((1 - tx) * at(r0 + 1, c0) + tx * at(r0 + 1, c1));
  if (std::isnan(v)) {
    throw InvalidArgument("geoid: no value near " + fmt_num(lat_deg) + ", " + fmt_num(lon_deg) + " in '" +
                          file_.string() + "'");
  }
  return v;
}

}  // namespace nav4d::geo
