/// @file
/// @brief GNSS fix readers: CSV and NMEA 0183.
#include "nav4d/io/gnss_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/io/csv_reader.hpp"

namespace nav4d::io {
namespace fs = std::filesystem;
namespace {

std::string lower(std::string_view s) {
  std::string o(s);
  for (char& ch : o) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto f = o.find_first_not_of(" \t\"");
  const auto l = o.find_last_not_of(" \t\"");
  return f == std::string::npos ? std::string() : o.substr(f, l - f + 1);
}

void require_increasing(const GnssLog& log, const imu::GnssFix& f, const std::string& file, std::size_t line) {
  if (!log.fixes.empty() && f.t_ns <= log.fixes.back().t_ns) {
    throw ParseError(file, line, "t_s",
                     "fix time " + fmt_num(static_cast<double>(f.t_ns) * 1e-9) + " s is not after the previous " +
                         fmt_num(static_cast<double>(log.fixes.back().t_ns) * 1e-9) +
                         " s (fixes must be in time order)");
  }
}

}  // namespace

void validate_fix(const imu::GnssFix& f, const std::string& file, std::size_t line) {
  const auto& g = f.position;
  if (!std::isfinite(g.lat_deg)) throw ParseError(file, line, "lat_deg", "latitude is " + fmt_num(g.lat_deg));
  if (!std::isfinite(g.lon_deg)) throw ParseError(file, line, "lon_deg", "longitude is " + fmt_num(g.lon_deg));
  if (!std::isfinite(g.h_m)) throw ParseError(file, line, "h_m", "height is " + fmt_num(g.h_m));
  if (g.lat_deg == 0.0 && g.lon_deg == 0.0) {
    throw ParseError(file, line, "lat_deg",
                     "latitude and longitude are both 0: a receiver without a fix writes that; drop the row");
  }
  if (std::abs(g.lat_deg) > 90.0) {
    throw ParseError(file, line, "lat_deg", "latitude " + fmt_num(g.lat_deg) + " is outside [-90, 90] deg");
  }
  if (std::abs(g.lon_deg) > 180.0) {
    throw ParseError(file, line, "lon_deg", "longitude " + fmt_num(g.lon_deg) + " is outside [-180, 180] deg");
  }
  if (g.h_m < -11000.0 || g.h_m > 100000.0) {
    throw ParseError(file, line, "h_m", "height " + fmt_num(g.h_m) + " m is outside [-11000, 100000] m");
  }
  if (f.sigma_h_m < 0.0 || !std::isfinite(f.sigma_h_m)) {
    throw ParseError(file, line, "sigma_h_m", "sigma " + fmt_num(f.sigma_h_m) + " must be > 0");
  }
  if (f.sigma_v_m < 0.0 || !std::isfinite(f.sigma_v_m)) {
    throw ParseError(file, line, "sigma_v_m", "sigma " + fmt_num(f.sigma_v_m) + " must be > 0");
  }
  if (f.speed_mps < 0.0) throw ParseError(file, line, "speed_mps", "speed " + fmt_num(f.speed_mps) + " is negative");
}

GnssLog read_gnss_csv(const fs::path& file) {
  LineReader reader(file);
  GnssLog log;
  log.format = "csv";
  std::string line;
  if (!reader.next(line)) throw ParseError(reader.name(), 0, "header", "empty file: a header line is expected");
  std::map<std::string, int> col;
  {
    std::size_t i = 0;
    CsvRow header(reader, line);
    static const std::map<std::string, std::string> kAliases = {{"t", "t_s"},
                                                                {"time", "t_s"},
                                                                {"t_s", "t_s"},
                                                                {"lat", "lat_deg"},
                                                                {"lat_deg", "lat_deg"},
                                                                {"latitude", "lat_deg"},
                                                                {"lon", "lon_deg"},
                                                                {"lon_deg", "lon_deg"},
                                                                {"longitude", "lon_deg"},
                                                                {"h", "h_m"},
                                                                {"h_m", "h_m"},
                                                                {"height", "h_m"},
                                                                {"sigma_h", "sigma_h_m"},
                                                                {"sigma_h_m", "sigma_h_m"},
                                                                {"sigma_v", "sigma_v_m"},
                                                                {"sigma_v_m", "sigma_v_m"},
                                                                {"speed", "speed_mps"},
                                                                {"speed_mps", "speed_mps"},
                                                                {"course", "course_deg"},
                                                                {"course_deg", "course_deg"},
                                                                {"epoch_s", "epoch_s"},
                                                                {"epoch", "epoch_s"}};
    for (i = 0; i < header.size(); ++i) {
      const std::string name = lower(header.field(i));
      const auto a = kAliases.find(name);
      if (a == kAliases.end()) {
        throw ParseError(reader.name(), reader.line_number(), std::string(header.field(i)),
                         "unknown column; expected t_s, lat_deg, lon_deg, h_m and optionally sigma_h_m, sigma_v_m, "
                         "speed_mps, course_deg, epoch_s");
      }
      col[a->second] = static_cast<int>(i);
    }
    for (const char* need : {"t_s", "lat_deg", "lon_deg", "h_m"}) {
      if (!col.count(need)) {
        throw ParseError(
            reader.name(), reader.line_number(), need,
            std::string("the header has no '") + need + "' column (t_s, lat_deg, lon_deg, h_m are required)");
      }
    }
  }
  const auto has = [&](const char* k) { return col.count(k) > 0; };
  const auto idx = [&](const char* k) { return static_cast<std::size_t>(col.at(k)); };
  while (reader.next(line)) {
    CsvRow row(reader, line);
    row.require_fields(col.size(), "GNSS fix");
    imu::GnssFix f;
    f.t_ns = static_cast<std::int64_t>(std::llround(row.number(idx("t_s"), "t_s") * 1e9));
    f.position = {row.number(idx("lat_deg"), "lat_deg"), row.number(idx("lon_deg"), "lon_deg"),
                  row.number(idx("h_m"), "h_m")};
    if (has("sigma_h_m")) {
      f.sigma_h_m = row.number(idx("sigma_h_m"), "sigma_h_m");
      if (!(f.sigma_h_m > 0)) {
        throw ParseError(reader.name(), reader.line_number(), "sigma_h_m",
                         "sigma " + fmt_num(f.sigma_h_m) + " must be > 0");
      }
    }
    if (has("sigma_v_m")) {
      f.sigma_v_m = row.number(idx("sigma_v_m"), "sigma_v_m");
      if (!(f.sigma_v_m > 0)) {
        throw ParseError(reader.name(), reader.line_number(), "sigma_v_m",
                         "sigma " + fmt_num(f.sigma_v_m) + " must be > 0");
      }
    }
    if (has("speed_mps") && has("course_deg")) {
      f.speed_mps = row.number(idx("speed_mps"), "speed_mps");
      f.course_rad = row.number(idx("course_deg"), "course_deg") * M_PI / 180.0;
    }
    if (has("epoch_s"))
      f.epoch_t_ns = static_cast<std::int64_t>(std::llround(row.number(idx("epoch_s"), "epoch_s") * 1e9));
    validate_fix(f, reader.name(), reader.line_number());
    require_increasing(log, f, reader.name(), reader.line_number());
    log.fixes.push_back(f);
  }
  if (log.fixes.empty()) throw ParseError(reader.name(), reader.line_number(), "t_s", "no fixes in the file");
  return log;
}

namespace {

/// The fields of a checksummed sentence, or nullopt for a wrong or missing checksum.
std::optional<std::vector<std::string>> nmea_fields(const std::string& s) {
  if (s.size() < 6 || s[0] != '$') return std::nullopt;
  const auto star = s.rfind('*');
  if (star == std::string::npos || star + 3 > s.size()) return std::nullopt;
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(s[i]);
  unsigned given = 0;
  for (std::size_t i = star + 1; i < star + 3; ++i) {
    const char ch = static_cast<char>(std::toupper(static_cast<unsigned char>(s[i])));
    if (!std::isxdigit(static_cast<unsigned char>(ch))) return std::nullopt;
    given = given * 16 + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(ch)) ? ch - '0' : ch - 'A' + 10);
  }
  if (given != sum) return std::nullopt;
  std::vector<std::string> out;
  std::size_t a = 1;
  while (true) {
    const auto c = s.find(',', a);
    if (c == std::string::npos || c > star) {
      out.push_back(s.substr(a, star - a));
      break;
    }
    out.push_back(s.substr(a, c - a));
    a = c + 1;
  }
  return out;
}

std::optional<double> num(const std::string& s) {
  if (s.empty()) return std::nullopt;
  const auto v = parse_double(s);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

/// ddmm.mmmm + hemisphere -> degrees.
std::optional<double> nmea_angle(const std::string& v, const std::string& hemi, int deg_digits) {
  const auto x = num(v);
  if (!x || v.size() < static_cast<std::size_t>(deg_digits)) return std::nullopt;
  const double d = std::floor(*x / 100.0);
  double a = d + (*x - 100.0 * d) / 60.0;
  if (hemi == "S" || hemi == "W")
    a = -a;
  else if (hemi != "N" && hemi != "E")
    return std::nullopt;
  return a;
}

/// hhmmss.sss -> seconds of the day.
std::optional<double> nmea_time(const std::string& v) {
  const auto x = num(v);
  if (!x || *x < 0) return std::nullopt;
  const double hh = std::floor(*x / 10000.0), mm = std::floor((*x - hh * 10000.0) / 100.0);
  const double ss = *x - hh * 10000.0 - mm * 100.0;
  if (hh > 23 || mm > 59 || ss >= 61) return std::nullopt;
  return hh * 3600.0 + mm * 60.0 + ss;
}

}  // namespace

GnssLog read_nmea(const fs::path& file, double utc_to_clock_s, double hdop_sigma_m) {
  LineReader reader(file);
  GnssLog log;
  log.format = "nmea";
  std::string line;
  double day_offset = 0.0, last_tod = -1.0;
  // Speed and course of RMC/VTG waiting for (or following) the GGA of the same time.
  std::optional<double> pend_tod, pend_speed, pend_course;
  const auto clock_of = [&](double tod) {
    if (last_tod >= 0 && tod < last_tod - 43200.0) day_offset += 86400.0;  // midnight
    last_tod = tod;
    return tod + day_offset + utc_to_clock_s;
  };
  while (reader.next(line)) {
    const auto f = nmea_fields(line);
    if (!f || f->empty() || (*f)[0].size() < 5) {
      ++log.skipped;
      continue;
    }
    const std::string type = (*f)[0].substr((*f)[0].size() - 3);
    const auto& v = *f;
    if (type == "GGA" && v.size() >= 12) {
      const auto tod = nmea_time(v[1]);
      const auto lat = nmea_angle(v[2], v[3], 4), lon = nmea_angle(v[4], v[5], 5);
      const auto quality = num(v[6]), hdop = num(v[8]), alt = num(v[9]), sep = num(v[11]);
      if (!tod || !lat || !lon || !quality || *quality == 0 || !alt) {
        ++log.skipped;
        continue;
      }
      imu::GnssFix fix;
      fix.t_ns = static_cast<std::int64_t>(std::llround(clock_of(*tod) * 1e9));
      fix.position = {*lat, *lon, *alt + sep.value_or(0.0)};
      if (hdop && *hdop > 0) {
        fix.sigma_h_m = hdop_sigma_m * *hdop;
        fix.sigma_v_m = 2.0 * fix.sigma_h_m;
      }
      if (pend_tod && std::abs(*pend_tod - *tod) < 1e-3 && pend_speed && pend_course) {
        fix.speed_mps = *pend_speed;
        fix.course_rad = *pend_course;
      }
      validate_fix(fix, reader.name(), reader.line_number());
      if (!log.fixes.empty() && fix.t_ns <= log.fixes.back().t_ns) {
        ++log.skipped;  // a repeated epoch
        continue;
      }
      log.fixes.push_back(fix);
    } else if (type == "RMC" && v.size() >= 9) {
      const auto tod = nmea_time(v[1]);
      const auto knots = num(v[7]), course = num(v[8]);
      if (!tod || v[2] != "A" || !knots) {
        ++log.skipped;
        continue;
      }
      pend_tod = tod;
      pend_speed = *knots * 0.514444;
      pend_course = course ? std::optional<double>(*course * M_PI / 180.0) : std::nullopt;
      // An RMC after its GGA: attach to that fix.
      if (!log.fixes.empty() && pend_course && std::isnan(log.fixes.back().speed_mps) &&
          std::abs(static_cast<double>(log.fixes.back().t_ns) * 1e-9 - (*tod + day_offset + utc_to_clock_s)) < 1e-3) {
        log.fixes.back().speed_mps = *pend_speed;
        log.fixes.back().course_rad = *pend_course;
      }
    } else if (type == "VTG" && v.size() >= 8) {
      const auto course = num(v[1]), kmh = num(v[7]);
      if (!course || !kmh) continue;
      if (!log.fixes.empty() && std::isnan(log.fixes.back().speed_mps)) {
        log.fixes.back().speed_mps = *kmh / 3.6;
        log.fixes.back().course_rad = *course * M_PI / 180.0;
      }
    } else if (type == "GSA") {
      // Dilution of precision and satellites in use: GGA's HDOP already sets the sigma.
    } else {
      ++log.skipped;
    }
  }
  if (log.fixes.empty()) {
    throw ParseError(reader.name(), reader.line_number(), "GGA",
                     "no usable GGA fix in the file (" + std::to_string(log.skipped) +
                         " sentences skipped: wrong checksum, no fix or another type)");
  }
  return log;
}

GnssLog read_gnss(const fs::path& file, double nmea_utc_to_clock_s) {
  LineReader reader(file);
  std::string line;
  if (reader.next(line) && !line.empty() && line[0] == '$') return read_nmea(file, nmea_utc_to_clock_s);
  return read_gnss_csv(file);
}

}  // namespace nav4d::io
