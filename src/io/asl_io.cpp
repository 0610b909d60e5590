/// @file
/// @brief ASL/EuRoC folders: reader and writer.
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <fstream>
#include <future>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/io/csv_reader.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "recording_validate.hpp"
#include "sensor_yaml.hpp"

namespace nav4d::io {
namespace fs = std::filesystem;
namespace {

/// The factor to rad/s (gyro) or m/s^2 of a data.csv header field's unit in brackets ("w_RS_S_x
/// [rad s^-1]"); a field without brackets is taken in the ASL units; nullopt for an unknown unit.
std::optional<double> asl_unit_scale(std::string_view field, bool gyro) {
  const auto open = field.find('[');
  const auto close = field.find(']', open == std::string_view::npos ? 0 : open);
  if (open == std::string_view::npos || close == std::string_view::npos) return 1.0;
  std::string unit;
  for (const char ch : field.substr(open + 1, close - open - 1)) {
    if (ch != ' ') unit.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
  }
  if (gyro) {
    if (unit == "rads^-1" || unit == "rad/s") return 1.0;
    if (unit == "degs^-1" || unit == "deg/s") return M_PI / 180.0;
  } else {
    if (unit == "ms^-2" || unit == "m/s^2") return 1.0;
    if (unit == "g") return 9.80665;
  }
  return std::nullopt;
}

/// Finds the folder that holds imu0/ (sequence folder, mav0, or the folder itself).
fs::path find_sensor_root(const fs::path& path) {
  for (const fs::path& cand : {path / "mav0", path}) {
    if (fs::is_directory(cand / "imu0")) return cand;
  }
  throw IoError("'" + path.string() + "' is not an ASL/EuRoC recording: expected mav0/imu0/data.csv or imu0/data.csv");
}

void read_imu_yaml(const fs::path& file, imu::Recording& rec) {
  const YAML::Node y = detail::load_sensor_yaml(file);
  if (!y.IsNull() && !y.IsMap()) {
    throw ParseError(file.string(), static_cast<std::size_t>(y.Mark().line + 1), "",
                     "unexpected YAML structure: an IMU sensor.yaml is a map of keys (gyroscope_noise_density, ...)");
  }
  try {
    if (y["gyroscope_noise_density"]) {
      imu::ImuNoise n;
      n.gyro_noise_density = detail::yaml_positive(y, "gyroscope_noise_density", file);
      n.gyro_random_walk = detail::yaml_positive(y, "gyroscope_random_walk", file);
      n.accel_noise_density = detail::yaml_positive(y, "accelerometer_noise_density", file);
      n.accel_random_walk = detail::yaml_positive(y, "accelerometer_random_walk", file);
      rec.noise = n;
    }
    if (y["T_BS"] && y["T_BS"]["data"]) rec.t_body_sensor = detail::yaml_transform(y["T_BS"]["data"], file);
  } catch (const YAML::Exception& e) {
    // Not a map of keys (a scalar or a list at the top, T_BS a scalar): yaml-cpp refuses the look-up.
    throw ParseError(file.string(), static_cast<std::size_t>(e.mark.line + 1), "",
                     "unexpected YAML structure: " + e.msg + " (an IMU sensor.yaml is a map of keys)");
  }
}

}  // namespace

namespace {

/// Rows of an EuRoC ground-truth file, one by one.
class TruthRows {
 public:
  explicit TruthRows(const fs::path& file) : reader_(file) {}
  /// The next sample; false at the end.
  bool next(imu::TruthSample& s) {
    while (reader_.next(line_)) {
      if (line_[0] == '#') continue;
      CsvRow row(reader_, line_);
      row.require_fields(8, "timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z");
      s = imu::TruthSample{};
      s.t_ns = row.stamp_ns(0, "timestamp");
      s.p_world = {row.number(1, "p_x"), row.number(2, "p_y"), row.number(3, "p_z")};
      Eigen::Quaterniond q(row.number(4, "q_w"), row.number(5, "q_x"), row.number(6, "q_y"), row.number(7, "q_z"));
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        throw ParseError(reader_.name(), reader_.line_number(), "q",
                         "quaternion norm " + std::to_string(q.norm()) + " is not 1");
      }
      s.q_world_body = q.normalized();
      if (row.size() >= 17) {
        s.v_world = Eigen::Vector3d(row.number(8, "v_x"), row.number(9, "v_y"), row.number(10, "v_z"));
        s.gyro_bias = Eigen::Vector3d(row.number(11, "bw_x"), row.number(12, "bw_y"), row.number(13, "bw_z"));
        s.accel_bias = Eigen::Vector3d(row.number(14, "ba_x"), row.number(15, "ba_y"), row.number(16, "ba_z"));
      }
      if (have_last_ && s.t_ns <= last_t_ns_) {
        throw ParseError(reader_.name(), reader_.line_number(), "timestamp", "timestamps must increase strictly");
      }
      last_t_ns_ = s.t_ns;
      have_last_ = true;
      return true;
    }
    return false;
  }
  [[nodiscard]] std::uintmax_t size_bytes() const { return reader_.size_bytes(); }

 private:
  LineReader reader_;
  std::string line_;
  std::int64_t last_t_ns_ = 0;
  bool have_last_ = false;
};

/// Rows of an ASL imu0/data.csv (units from its header) or mag0/data.csv, one by one.
class ImuRows {
 public:
  ImuRows(const fs::path& file, bool drop_exact_duplicates)
      : reader_(file), drop_exact_duplicates_(drop_exact_duplicates) {}
  /// Appends the next sample to rec.imu (through detail::append_imu: order and duplicates checked
  /// against rec.imu.back()); false at the end.
  bool next(imu::Recording& rec) {
    while (reader_.next(line_)) {
      if (line_[0] == '#') {
        if (!header_seen_) {
          header_seen_ = true;
          const CsvRow header(reader_, line_);
          for (std::size_t i = 1; i < header.size() && i <= 6; ++i) {
            const auto unit = asl_unit_scale(header.field(i), i <= 3);
            if (!unit) {
              throw ParseError(reader_.name(), reader_.line_number(), std::string(trim(header.field(i))),
                               i <= 3 ? "unknown unit; expected [rad s^-1] or [deg s^-1]"
                                      : "unknown unit; expected [m s^-2] or [g]");
            }
            (i <= 3 ? gyro_scale_ : accel_scale_) = *unit;
          }
        }
        continue;
      }
      header_seen_ = true;  // a header only counts before the first row
      CsvRow row(reader_, line_);
      // Rows whose six sample fields are all empty are spreadsheet trailers (",,,,,,",
      // "Step: 0.005 = 1/200,,,,,,"): skipped and counted, not an error.
      bool empty_sample = row.size() >= 2;
      for (std::size_t i = 1; i < row.size() && empty_sample; ++i) {
        empty_sample = row.field(i).find_first_not_of(" \t\r") == std::string_view::npos;
      }
      if (empty_sample) {
        ++rec.repairs.junk_rows_skipped;
        continue;
      }
      row.require_fields(7, "timestamp [ns], w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s^2]");
      imu::ImuSample s;
      s.t_ns = row.stamp_ns(0, "timestamp [ns]");
      s.gyro_radps = gyro_scale_ *
                     Eigen::Vector3d(row.number(1, "w_RS_S_x"), row.number(2, "w_RS_S_y"), row.number(3, "w_RS_S_z"));
      s.accel_mps2 = accel_scale_ *
                     Eigen::Vector3d(row.number(4, "a_RS_S_x"), row.number(5, "a_RS_S_y"), row.number(6, "a_RS_S_z"));
      const std::size_t before = rec.imu.size();
      detail::append_imu(rec, s, reader_.name(), reader_.line_number(), drop_exact_duplicates_);
      if (rec.imu.size() > before) return true;
    }
    return false;
  }
  [[nodiscard]] std::uintmax_t size_bytes() const { return reader_.size_bytes(); }
  [[nodiscard]] double progress() const {
    return reader_.size_bytes() == 0
               ? 0.0
               : static_cast<double>(reader_.bytes_consumed()) / static_cast<double>(reader_.size_bytes());
  }

 private:
  LineReader reader_;
  std::string line_;
  bool drop_exact_duplicates_;
  bool header_seen_ = false;
  double gyro_scale_ = 1.0, accel_scale_ = 1.0;  // to rad/s and m/s^2, from the header's units
};

class MagRows {
 public:
  explicit MagRows(const fs::path& file) : reader_(file) {}
  /// Appends the next sample to rec.mag (order checked by detail::append_mag); false at the end.
  bool next(imu::Recording& rec) {
    while (reader_.next(line_)) {
      if (line_[0] == '#') continue;
      CsvRow row(reader_, line_);
      row.require_fields(4, "timestamp [ns], m_x, m_y, m_z [uT]");
      imu::MagSample m;
      m.t_ns = row.stamp_ns(0, "timestamp [ns]");
      m.field_ut = {row.number(1, "m_x [uT]"), row.number(2, "m_y [uT]"), row.number(3, "m_z [uT]")};
      const std::size_t before = rec.mag.size();
      detail::append_mag(rec, m, reader_.name(), reader_.line_number());
      if (rec.mag.size() > before) return true;
    }
    return false;
  }

 private:
  LineReader reader_;
  std::string line_;
};

}  // namespace

std::vector<imu::TruthSample> read_euroc_groundtruth(const fs::path& file) {
  TruthRows rows(file);
  std::vector<imu::TruthSample> out;
  reserve_large(out, static_cast<std::size_t>(rows.size_bytes() / 16 + 1));  // rows >= 16 bytes
  imu::TruthSample s;
  while (rows.next(s)) out.push_back(s);
  return out;
}

/// An ASL folder read chunk by chunk: imu0/data.csv, mag0/data.csv and the ground truth side by
/// side, each chunk holding a block of IMU samples with the magnetometer and truth samples up to
/// its last IMU stamp. The first chunk (the head) is checked as a whole recording is
/// (detail::finish_recording); later chunks for their values and gaps (detail::check_chunk).
struct AslSource::Impl {
  std::string imu_file;
  ImuRows imu;
  std::optional<MagRows> mag;
  std::optional<TruthRows> truth;
  std::size_t chunk_samples;
  imu::Recording info;
  imu::Recording imu_work;  // the previous chunk's last IMU sample (order checks) and the new ones
  imu::Recording mag_work;  // the last magnetometer sample given out and the one read ahead
  std::optional<imu::MagSample> mag_next;
  std::optional<imu::TruthSample> truth_next;
  bool imu_done = false;
  bool head_done = false;
  detail::ChunkCheck check;

  Impl(const fs::path& path, const ReadOptions& options, std::size_t chunk)
      : imu_file((find_sensor_root(path) / "imu0" / "data.csv").string()),
        imu(imu_file, options.drop_exact_duplicates),
        chunk_samples(chunk) {
    const fs::path root = find_sensor_root(path);
    reserve_large(imu_work.imu, static_cast<std::size_t>(
                                    std::min<std::uintmax_t>(chunk, imu.size_bytes() / 14 + 1)));  // rows >= 14 bytes
    info.source = path.string();
    info.format = imu::RecordingFormat::kAsl;
    if (fs::exists(root / "imu0" / "sensor.yaml")) read_imu_yaml(root / "imu0" / "sensor.yaml", info);
    if (fs::exists(root / "mag0" / "data.csv")) mag.emplace(root / "mag0" / "data.csv");
    for (const char* gt : {"state_groundtruth_estimate0", "gt0"}) {
      if (fs::exists(root / gt / "data.csv")) {
        truth.emplace(root / gt / "data.csv");
        break;
      }
    }
  }

  /// Moves the magnetometer samples up to t_ns (all: every one left) into `into`.
  std::size_t take_mag(std::int64_t t_ns, bool all, std::vector<imu::MagSample>& into) {
    std::size_t n = 0;
    while (mag) {
      if (!mag_next) {
        if (mag_work.mag.size() > 1) mag_work.mag.erase(mag_work.mag.begin(), mag_work.mag.end() - 1);
        if (!mag->next(mag_work)) break;
        mag_next = mag_work.mag.back();
      }
      if (!all && mag_next->t_ns > t_ns) break;
      into.push_back(*mag_next);
      mag_next.reset();
      ++n;
    }
    return n;
  }

  void take_truth(std::int64_t t_ns, bool all, std::vector<imu::TruthSample>& into) {
    while (truth) {
      if (!truth_next) {
        imu::TruthSample s;
        if (!truth->next(s)) break;
        truth_next = s;
      }
      if (!all && truth_next->t_ns > t_ns) break;
      into.push_back(*truth_next);
      truth_next.reset();
    }
  }

  bool next(imu::Recording& chunk) {
    chunk.imu.clear();
    chunk.mag.clear();
    chunk.truth.clear();
    if (imu_done && head_done) return false;
    const std::size_t offset = imu_work.imu.empty() ? 0 : 1;  // the sentinel
    while (imu_work.imu.size() - offset < chunk_samples) {
      if (!imu.next(imu_work)) {
        imu_done = true;
        break;
      }
    }
    if (offset == 0) {
      chunk.imu = std::move(imu_work.imu);
      imu_work.imu.clear();
    } else {
      chunk.imu.assign(imu_work.imu.begin() + 1, imu_work.imu.end());
    }
    if (!chunk.imu.empty()) {
      imu_work.imu.erase(imu_work.imu.begin(), imu_work.imu.end());
      imu_work.imu.push_back(chunk.imu.back());
      imu_work.imu.reserve(chunk_samples < 1'000'000 ? chunk_samples + 1 : 1);
    }
    chunk.repairs = {};
    chunk.repairs.exact_duplicates_dropped = imu_work.repairs.exact_duplicates_dropped;
    chunk.repairs.junk_rows_skipped = imu_work.repairs.junk_rows_skipped;
    imu_work.repairs = {};
    if (!chunk.imu.empty()) {
      const std::int64_t t_last = chunk.imu.back().t_ns;
      take_mag(t_last, false, chunk.mag);
      take_truth(t_last, imu_done, chunk.truth);
    }
    std::size_t mag_after_end = 0;
    if (imu_done) {
      // Magnetometer samples after the last IMU sample carry nothing: counted as dropped.
      std::vector<imu::MagSample> rest;
      mag_after_end = take_mag(0, true, rest);
    }
    chunk.repairs.exact_duplicates_dropped += mag_work.repairs.exact_duplicates_dropped;
    mag_work.repairs = {};
    if (!head_done) chunk.warnings.clear();
    chunk.repairs.mag_samples_dropped += mag_after_end;
    return detail::check_next_chunk(chunk, imu_file, head_done, check, info);
  }
};

AslSource::AslSource(const fs::path& path, const ReadOptions& options, std::size_t chunk_samples)
    : impl_(std::make_unique<Impl>(path, options, std::max<std::size_t>(2, chunk_samples))) {}
AslSource::~AslSource() = default;
bool AslSource::next(imu::Recording& chunk) { return impl_->next(chunk); }
const imu::Recording& AslSource::info() const { return impl_->info; }
double AslSource::progress() const { return impl_->imu_done ? 1.0 : impl_->imu.progress(); }

imu::Recording read_asl(const fs::path& path, const ReadOptions& options) {
  AslSource source(path, options, std::numeric_limits<std::size_t>::max() / 2);
  return imu::read_all(source);
}

AslWriter::AslWriter(const fs::path& dir, const imu::Recording& info)
    : root_(dir / "mav0"), source_(info.source), noise_(info.noise.value_or(imu::ImuNoise{})) {
  ensure_directory(root_ / "imu0");
  imu_.emplace(root_ / "imu0" / "data.csv");
  imu_->stream() << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
                 << std::setprecision(12);
}

AslWriter::~AslWriter() = default;

void AslWriter::add(const imu::Recording& chunk) {
  if (rate_hz_ == 0.0) rate_hz_ = chunk.imu_rate_hz();
  std::ostream& os = imu_->stream();
  for (const auto& s : chunk.imu) {
    os << s.t_ns << ',' << s.gyro_radps.x() << ',' << s.gyro_radps.y() << ',' << s.gyro_radps.z() << ','
       << s.accel_mps2.x() << ',' << s.accel_mps2.y() << ',' << s.accel_mps2.z() << '\n';
  }
  if (!chunk.mag.empty() && !mag_) {
    ensure_directory(root_ / "mag0");
    mag_.emplace(root_ / "mag0" / "data.csv");
    mag_->stream() << "#timestamp [ns],m_x [uT],m_y [uT],m_z [uT]\n" << std::setprecision(10);
  }
  for (const auto& m : chunk.mag) {
    mag_->stream() << m.t_ns << ',' << m.field_ut.x() << ',' << m.field_ut.y() << ',' << m.field_ut.z() << '\n';
  }
  if (!chunk.truth.empty() && !truth_) {
    ensure_directory(root_ / "state_groundtruth_estimate0");
    truth_.emplace(root_ / "state_groundtruth_estimate0" / "data.csv");
    truth_->stream() << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
                        "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], "
                        "b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
                        "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n"
                     << std::setprecision(10);
  }
  for (const auto& g : chunk.truth) {
    const Eigen::Vector3d v = g.v_world.value_or(Eigen::Vector3d::Zero());
    const Eigen::Vector3d bw = g.gyro_bias.value_or(Eigen::Vector3d::Zero());
    const Eigen::Vector3d ba = g.accel_bias.value_or(Eigen::Vector3d::Zero());
    truth_->stream() << g.t_ns << ',' << g.p_world.x() << ',' << g.p_world.y() << ',' << g.p_world.z() << ','
                     << g.q_world_body.w() << ',' << g.q_world_body.x() << ',' << g.q_world_body.y() << ','
                     << g.q_world_body.z() << ',' << v.x() << ',' << v.y() << ',' << v.z() << ',' << bw.x() << ','
                     << bw.y() << ',' << bw.z() << ',' << ba.x() << ',' << ba.y() << ',' << ba.z() << '\n';
  }
}

void AslWriter::commit() {
  imu_->commit();
  write_file_atomically(root_ / "imu0" / "sensor.yaml", [&](std::ostream& os) {
    os << "%YAML:1.0\nsensor_type: imu\ncomment: " << source_ << "\n"
       << "T_BS:\n  cols: 4\n  rows: 4\n  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,\n"
       << "         0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
       << "rate_hz: " << rate_hz_ << "\n"
       << std::setprecision(6) << "gyroscope_noise_density: " << noise_.gyro_noise_density
       << "\ngyroscope_random_walk: " << noise_.gyro_random_walk
       << "\naccelerometer_noise_density: " << noise_.accel_noise_density
       << "\naccelerometer_random_walk: " << noise_.accel_random_walk << "\n";
  });
  if (mag_) mag_->commit();
  if (truth_) truth_->commit();
}

void write_asl(const imu::Recording& rec, const fs::path& dir) {
  AslWriter writer(dir, rec);
  writer.add(rec);
  writer.commit();
}

imu::Recording read_recording(const fs::path& path, const ReadOptions& options) {
  if (!fs::exists(path)) throw IoError("recording '" + path.string() + "' does not exist");
  if (fs::is_directory(path)) {
    if (find_comma_segment(path)) return read_comma2k19(path, options);
    return read_asl(path, options);
  }
  if (is_broad_trial(path)) return read_broad(path, options);
  if (is_indoor_trace(path)) return read_indoor_trace(path).rec;
  return read_csv_log(path, options);
}

bool is_broad_trial(const fs::path& path) {
  const std::string ext = path.extension().string();
  return ext == ".hdf5" || ext == ".h5";
}

bool is_csv_log(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && !is_broad_trial(path) && !is_indoor_trace(path);
}

}  // namespace nav4d::io
