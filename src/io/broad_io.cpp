/// @file
/// @brief BROAD benchmark trials (HDF5, libhdf5 C API).
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/io/recording_io.hpp"
#include "recording_validate.hpp"

namespace nav4d::io {
namespace {

/// Closes an HDF5 handle on scope exit.
struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Handle() {
    if (id >= 0) close(id);
  }
};

std::vector<double> read_matrix(hid_t file, const std::string& fname, const char* name, std::size_t cols,
                                std::size_t& rows) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) {
    throw ParseError(fname, 0, name, std::string("dataset '") + name + "' is missing");
  }
  H5Handle ds{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) throw ParseError(fname, 0, name, "cannot open dataset");
  H5Handle space{H5Dget_space(ds.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  const std::size_t c = rank == 1 ? 1 : static_cast<std::size_t>(dims[1]);
  if ((rank != 1 && rank != 2) || c != cols) {
    throw ParseError(fname, 0, name,
                     "expected shape N x " + std::to_string(cols) + ", got rank " + std::to_string(rank) + " with " +
                         std::to_string(c) + " columns");
  }
  rows = static_cast<std::size_t>(dims[0]);
  std::vector<double> data(rows * cols);
  if (H5Dread(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    throw ParseError(fname, 0, name, "cannot read as float64");
  }
  return data;
}

/// The movement mask: an int8 enum {FALSE=0, TRUE=1}; read in its own native type.
std::vector<double> read_mask(hid_t file, const std::string& fname, const char* name, std::size_t& rows) {
  H5Handle ds{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) throw ParseError(fname, 0, name, "cannot open dataset");
  H5Handle space{H5Dget_space(ds.id), H5Sclose};
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  if (rank != 1 && !(rank == 2 && dims[1] == 1)) throw ParseError(fname, 0, name, "expected shape N");
  rows = static_cast<std::size_t>(dims[0]);
  H5Handle ftype{H5Dget_type(ds.id), H5Tclose};
  H5Handle mtype{H5Tget_native_type(ftype.id, H5T_DIR_ASCEND), H5Tclose};
  const std::size_t size = H5Tget_size(mtype.id);
  if (size != 1 && size != 2 && size != 4 && size != 8) throw ParseError(fname, 0, name, "unsupported element size");
  std::vector<unsigned char> raw(rows * size);
  if (H5Dread(ds.id, mtype.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) {
    throw ParseError(fname, 0, name, "cannot read");
  }
  std::vector<double> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    long long v = 0;
    switch (size) {
      case 1: {
        std::int8_t x;
        std::memcpy(&x, &raw[i], 1);
        v = x;
        break;
      }
      case 2: {
        std::int16_t x;
        std::memcpy(&x, &raw[2 * i], 2);
        v = x;
        break;
      }
      case 4: {
        std::int32_t x;
        std::memcpy(&x, &raw[4 * i], 4);
        v = x;
        break;
      }
      default: {
        std::int64_t x;
        std::memcpy(&x, &raw[8 * i], 8);
        v = x;
        break;
      }
    }
    out[i] = static_cast<double>(v);
  }
  return out;
}

}  // namespace

imu::Recording read_broad(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string fname = path.string();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by us, not printed
  H5Handle file{H5Fopen(fname.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw IoError("cannot open '" + fname + "' as HDF5");
  double rate = 0.0;
  {
    if (H5Aexists(file.id, "sampling_rate") <= 0) {
      throw ParseError(fname, 0, "sampling_rate", "root attribute 'sampling_rate' is missing");
    }
    H5Handle attr{H5Aopen(file.id, "sampling_rate", H5P_DEFAULT), H5Aclose};
    if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &rate) < 0 || !(rate > 0) || !std::isfinite(rate)) {
      throw ParseError(fname, 0, "sampling_rate", "must be a finite number > 0");
    }
  }
  std::size_t n = 0;
  std::size_t n2 = 0;
  const auto gyr = read_matrix(file.id, fname, "imu_gyr", 3, n);
  const auto acc = read_matrix(file.id, fname, "imu_acc", 3, n2);
  if (n2 != n) throw ParseError(fname, 0, "imu_acc", "row count differs from imu_gyr");
  std::vector<double> mag;
  if (H5Lexists(file.id, "imu_mag", H5P_DEFAULT) > 0) {
    mag = read_matrix(file.id, fname, "imu_mag", 3, n2);
    if (n2 != n) throw ParseError(fname, 0, "imu_mag", "row count differs from imu_gyr");
  }
  std::vector<double> quat;
  std::vector<double> pos;
  std::vector<double> movement;
  if (H5Lexists(file.id, "opt_quat", H5P_DEFAULT) > 0) {
    quat = read_matrix(file.id, fname, "opt_quat", 4, n2);
    if (n2 != n) throw ParseError(fname, 0, "opt_quat", "row count differs from imu_gyr");
  }
  if (H5Lexists(file.id, "opt_pos", H5P_DEFAULT) > 0) {
    pos = read_matrix(file.id, fname, "opt_pos", 3, n2);
    if (n2 != n) throw ParseError(fname, 0, "opt_pos", "row count differs from imu_gyr");
  }
  if (H5Lexists(file.id, "movement", H5P_DEFAULT) > 0) {
    movement = read_mask(file.id, fname, "movement", n2);
    if (n2 != n) throw ParseError(fname, 0, "movement", "row count differs from imu_gyr");
  }
  imu::Recording rec;
  rec.source = fname;
  rec.format = imu::RecordingFormat::kBroad;
  rec.truth_frame = WorldFrame::kEnu;
  rec.imu.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    imu::ImuSample s;
    s.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(i) * 1e9 / rate));
    s.gyro_radps = {gyr[3 * i], gyr[3 * i + 1], gyr[3 * i + 2]};
    s.accel_mps2 = {acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]};
    if (!s.gyro_radps.allFinite() || !s.accel_mps2.allFinite()) {
      throw ParseError(fname, i + 1, "imu_gyr/imu_acc", "row " + std::to_string(i) + " is not finite (NaN or inf)");
    }
    detail::append_imu(rec, s, fname, i + 1, options.drop_exact_duplicates);
    if (!mag.empty()) {
      const Eigen::Vector3d m(mag[3 * i], mag[3 * i + 1], mag[3 * i + 2]);
      if (!m.allFinite()) throw ParseError(fname, i + 1, "imu_mag", "row is not finite");
      rec.mag.push_back({s.t_ns, m});
    }
    if (!quat.empty()) {
      imu::TruthSample g;
      g.t_ns = s.t_ns;
      const Eigen::Vector4d q(quat[4 * i], quat[4 * i + 1], quat[4 * i + 2], quat[4 * i + 3]);
      g.orientation_valid = q.allFinite() && std::abs(q.norm() - 1.0) < 1e-3;
      if (g.orientation_valid) g.q_world_body = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
      if (!pos.empty()) {
        g.p_world = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
        g.position_valid = g.p_world.allFinite();
        if (!g.position_valid) g.p_world.setZero();
      } else {
        g.position_valid = false;
      }
      g.scored = movement.empty() || movement[i] == 1.0;
      rec.truth.push_back(g);
    }
  }
  detail::finish_recording(rec, fname);
  return rec;
}

}  // namespace nav4d::io
