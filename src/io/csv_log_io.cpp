/// @file
/// @brief Single-file CSV IMU logs with units in the header (x-io style).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/io/csv_reader.hpp"
#include "nav4d/io/recording_io.hpp"
#include "recording_validate.hpp"

namespace nav4d::io {
namespace {

constexpr double kStandardGravity = 9.80665;

struct Column {
  int index = -1;
  double scale = 1.0;  // to SI (rad/s, m/s^2, uT, ns)
  std::string name;
};

/// Splits "Gyroscope X (deg/s)" into lower-case name and unit.
void name_and_unit(std::string_view header, std::string& name, std::string& unit) {
  const std::string h(trim(header));
  const auto open = h.find_first_of("([");
  if (open == std::string::npos) {
    name = to_lower(h);
    unit.clear();
    return;
  }
  const auto close = h.find_first_of(")]", open);
  name = to_lower(trim(std::string_view(h).substr(0, open)));
  unit = to_lower(
      trim(std::string_view(h).substr(open + 1, close == std::string::npos ? std::string::npos : close - open - 1)));
}

std::optional<double> gyro_scale(const std::string& u) {
  if (u == "deg/s" || u == "dps" || u == "°/s") return M_PI / 180.0;
  if (u == "rad/s" || u == "rad s^-1" || u == "rad s-1") return 1.0;
  return std::nullopt;
}
std::optional<double> accel_scale(const std::string& u) {
  if (u == "g") return kStandardGravity;
  if (u == "m/s^2" || u == "m/s2" || u == "m s^-2" || u == "m/s²") return 1.0;
  return std::nullopt;
}
std::optional<double> mag_scale(const std::string& u) {
  if (u == "ut" || u == "µt" || u == "microtesla") return 1.0;
  if (u == "g" || u == "gauss") return 100.0;
  if (u == "mg" || u == "milligauss") return 0.1;
  if (u == "nt") return 1e-3;
  return std::nullopt;
}
std::optional<double> time_scale(const std::string& u) {
  if (u == "s") return 1e9;
  if (u == "ms") return 1e6;
  if (u == "us" || u == "µs") return 1e3;
  if (u == "ns") return 1.0;
  return std::nullopt;
}

int axis_of(const std::string& name) {
  if (name.empty()) return -1;
  const char last = name.back();
  if (last == 'x') return 0;
  if (last == 'y') return 1;
  if (last == 'z') return 2;
  return -1;
}

/// The header's columns: which holds what, in which unit.
struct CsvLayout {
  Column time;
  Column gyro[3];
  Column accel[3];
  Column mag[3];
  bool has_mag = false;
  std::size_t needed = 0;  ///< fields a row must have
};

/// Reads and checks the header line (the reader then stands at the first row).
CsvLayout read_header(LineReader& reader, const ReadOptions& options) {
  CsvLayout l;
  Column& time = l.time;
  Column* gyro = l.gyro;
  Column* accel = l.accel;
  Column* mag = l.mag;
  std::string line;
  if (!reader.next(line)) throw ParseError(reader.name(), 1, "", "file is empty; expected a header line");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark (spreadsheet exports)
  // What a header that names no known column most likely means, for the messages below.
  const std::string hint = line.find(',') == std::string::npos && line.find(';') != std::string::npos
                               ? " (the header is separated by semicolons; nav4d reads comma-separated values)"
                           : line.find(',') == std::string::npos && line.find('\t') != std::string::npos
                               ? " (the header is separated by tabs; nav4d reads comma-separated values)"
                               : "";
  CsvRow header(reader, line);
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::string name;
    std::string unit;
    name_and_unit(header.field(i), name, unit);
    const int ax = axis_of(name);
    const auto bad_unit = [&](const char* expected) {
      throw ParseError(reader.name(), 1, std::string(trim(header.field(i))),
                       "unknown unit '" + unit + "'; expected " + expected);
    };
    // A quantity given twice is refused (which of the two is meant?), not taken from the last.
    const auto once = [&](const Column& c) {
      if (c.index >= 0) {
        throw ParseError(reader.name(), 1, std::string(trim(header.field(i))),
                         "column " + std::to_string(i + 1) + " repeats column " + std::to_string(c.index + 1) + " ('" +
                             std::string(trim(header.field(static_cast<std::size_t>(c.index)))) +
                             "'); expected each quantity once");
      }
    };
    if (name == "time" || name == "timestamp" || name == "#timestamp" || name == "t") {
      const auto s = time_scale(unit.empty() ? "s" : unit);
      if (!s) bad_unit("s, ms, us or ns");
      once(time);
      time = {static_cast<int>(i), *s, name};
    } else if (name.find("gyro") != std::string::npos && ax >= 0) {
      const auto s = gyro_scale(unit);
      if (!s) bad_unit("deg/s or rad/s");
      once(gyro[ax]);
      gyro[ax] = {static_cast<int>(i), *s, std::string(trim(header.field(i)))};
    } else if (name.find("acc") != std::string::npos && ax >= 0) {
      const auto s = accel_scale(unit);
      if (!s) bad_unit("g or m/s^2");
      once(accel[ax]);
      accel[ax] = {static_cast<int>(i), *s, std::string(trim(header.field(i)))};
    } else if (name.find("mag") != std::string::npos && ax >= 0) {
      const auto s = mag_scale(unit);
      if (!s) bad_unit("uT, G (Gauss), mG or nT");
      once(mag[ax]);
      mag[ax] = {static_cast<int>(i), *s, std::string(trim(header.field(i)))};
    }
  }
  for (int a = 0; a < 3; ++a) {
    const char* axn[] = {"X", "Y", "Z"};
    if (gyro[a].index < 0) {
      throw ParseError(reader.name(), 1, "",
                       std::string("missing column 'Gyroscope ") + axn[a] + " (deg/s|rad/s)'" + hint);
    }
    if (accel[a].index < 0) {
      throw ParseError(reader.name(), 1, "",
                       std::string("missing column 'Accelerometer ") + axn[a] + " (g|m/s^2)'" + hint);
    }
  }
  l.has_mag = mag[0].index >= 0 && mag[1].index >= 0 && mag[2].index >= 0;
  const bool has_mag = l.has_mag;
  if (time.index < 0 && !options.rate_hz) {
    throw ParseError(reader.name(), 1, "", "no time column ('Time (s)'); give the sample rate (--rate HZ)");
  }
  // Between a sample every 1000 s and one every nanosecond (the stamps' unit).
  if (options.rate_hz && !(*options.rate_hz >= 1e-3 && *options.rate_hz <= 1e9)) {
    throw InvalidArgument("rate = " + fmt_num(*options.rate_hz) + " Hz must be in [0.001, 1e9]");
  }
  std::size_t& needed = l.needed;
  for (int a = 0; a < 3; ++a) {
    needed =
        std::max({needed, static_cast<std::size_t>(gyro[a].index + 1), static_cast<std::size_t>(accel[a].index + 1),
                  has_mag ? static_cast<std::size_t>(mag[a].index + 1) : 0});
  }
  needed = std::max(needed, static_cast<std::size_t>(time.index + 1));
  return l;
}

}  // namespace

/// The rows after the header, chunk by chunk: the previous chunk's last IMU and magnetometer
/// samples stay in `work` (as the order checks' predecessors) and are not given out again.
struct CsvLogSource::Impl {
  LineReader reader;
  ReadOptions options;
  CsvLayout layout;
  std::size_t chunk_samples;
  imu::Recording info;
  imu::Recording work;
  std::size_t rows = 0;  ///< rows read (the sample index of a log without a time column)
  std::optional<Eigen::Vector3d> last_mag;
  bool done = false, head_done = false;
  detail::ChunkCheck check;

  Impl(const std::filesystem::path& path, const ReadOptions& o, std::size_t chunk)
      : reader(path), options(o), layout(read_header(reader, o)), chunk_samples(chunk) {
    info.source = path.string();
    info.format = imu::RecordingFormat::kCsv;
  }

  /// Reads one row into `work`.
  void add_row(const std::string& line) {
    const CsvLayout& l = layout;
    CsvRow row(reader, line);
    row.require_fields(l.needed, "as many as the header's IMU columns");
    imu::ImuSample s;
    if (l.time.index >= 0) {
      const double tv = row.number(static_cast<std::size_t>(l.time.index), l.time.name);
      s.t_ns = static_cast<std::int64_t>(std::llround(tv * l.time.scale));
    } else {
      s.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(rows) * 1e9 / *options.rate_hz));
    }
    for (int a = 0; a < 3; ++a) {
      s.gyro_radps(a) = row.number(static_cast<std::size_t>(l.gyro[a].index), l.gyro[a].name) * l.gyro[a].scale;
      s.accel_mps2(a) = row.number(static_cast<std::size_t>(l.accel[a].index), l.accel[a].name) * l.accel[a].scale;
    }
    const std::size_t before = work.imu.size();
    detail::append_imu(work, s, reader.name(), reader.line_number(), options.drop_exact_duplicates);
    if (l.has_mag && work.imu.size() > before) {
      Eigen::Vector3d m;
      for (int a = 0; a < 3; ++a) {
        m(a) = row.number(static_cast<std::size_t>(l.mag[a].index), l.mag[a].name) * l.mag[a].scale;
      }
      // A held (repeated) magnetometer value is not a new measurement.
      if (!last_mag || m != *last_mag) {
        detail::append_mag(work, {s.t_ns, m}, reader.name(), reader.line_number());
        last_mag = m;
      }
    }
    ++rows;
  }

  bool next(imu::Recording& chunk) {
    chunk = imu::Recording{};
    chunk.source = info.source;
    chunk.format = info.format;
    const std::size_t imu_kept = work.imu.empty() ? 0 : 1, mag_kept = work.mag.empty() ? 0 : 1;
    std::string line;
    while (!done && work.imu.size() - imu_kept < chunk_samples) {
      if (!reader.next(line))
        done = true;
      else
        add_row(line);
    }
    detail::hand_on(work.imu, imu_kept, chunk.imu);
    detail::hand_on(work.mag, mag_kept, chunk.mag);
    chunk.repairs = work.repairs;
    work.repairs = {};
    return detail::check_next_chunk(chunk, reader.name(), head_done, check, info);
  }
};

CsvLogSource::CsvLogSource(const std::filesystem::path& path, const ReadOptions& options, std::size_t chunk_samples)
    : impl_(std::make_unique<Impl>(path, options, std::max<std::size_t>(2, chunk_samples))) {}
CsvLogSource::~CsvLogSource() = default;
bool CsvLogSource::next(imu::Recording& chunk) { return impl_->next(chunk); }
const imu::Recording& CsvLogSource::info() const { return impl_->info; }
double CsvLogSource::progress() const {
  const auto size = impl_->reader.size_bytes();
  return impl_->done || size == 0 ? 1.0
                                  : static_cast<double>(impl_->reader.bytes_consumed()) / static_cast<double>(size);
}

imu::Recording read_csv_log(const std::filesystem::path& path, const ReadOptions& options) {
  CsvLogSource source(path, options, std::numeric_limits<std::size_t>::max() / 2);
  return imu::read_all(source);
}

}  // namespace nav4d::io
