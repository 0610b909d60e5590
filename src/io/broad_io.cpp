/// @file
/// @brief BROAD benchmark trials (HDF5, libhdf5 C API).
#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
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

/// Deflate's largest expansion: n compressed bytes inflate to at most about 1032 n.
constexpr double kMaxInflation = 1032.0;

/// Refuses a dataset whose storage cannot hold what it declares, before anything is allocated or
/// read for it: a corrupt extent asks for terabytes, and libhdf5 1.10 reads past the end of a
/// compact dataset's bytes or of a chunk stored smaller than its shape. Unfiltered data is in the
/// file as it is; filtered (compressed) data inflates at most kMaxInflation times, whatever its
/// filters; no stored size counts beyond the file's. A chunk is at most the dataset's maximum
/// extent on each axis (libhdf5's own rule when it writes one).
void check_storage(hid_t file, hid_t ds, hid_t space, const std::string& fname, const char* name) {
  const H5Handle ftype{H5Dget_type(ds), H5Tclose};
  const std::size_t element = ftype.id < 0 ? 0 : H5Tget_size(ftype.id);
  const H5Handle dcpl{H5Dget_create_plist(ds), H5Pclose};
  const int filters = dcpl.id < 0 ? -1 : H5Pget_nfilters(dcpl.id);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t dims[H5S_MAX_RANK] = {};
  hsize_t maxdims[H5S_MAX_RANK] = {};
  hsize_t file_size = 0;
  if (element == 0 || filters < 0 || rank < 0 || H5Sget_simple_extent_dims(space, dims, maxdims) < 0 ||
      H5Fget_filesize(file, &file_size) < 0) {
    throw ParseError(fname, 0, name, "cannot read the dataset's type or storage");
  }
  const double inflation = filters > 0 ? kMaxInflation : 1.0;
  const auto bytes = [&](const hsize_t* extent) {
    double b = static_cast<double>(element);
    for (int u = 0; u < rank; ++u) b *= static_cast<double>(extent[u]);
    return b;
  };
  const double declared = bytes(dims);
  const double stored = static_cast<double>(std::min<hsize_t>(H5Dget_storage_size(ds), file_size));
  if (declared > inflation * stored) {
    std::string shape;
    for (int u = 0; u < rank; ++u) shape += (u ? " x " : "") + std::to_string(dims[u]);
    throw ParseError(fname, 0, name,
                     "declares " + shape + " values of " + std::to_string(element) + " bytes, but the file holds " +
                         std::to_string(static_cast<std::uint64_t>(stored)) + " bytes of it" +
                         (filters > 0 ? " compressed" : ""));
  }
  if (H5Pget_layout(dcpl.id) != H5D_CHUNKED) return;
  hsize_t chunk[H5S_MAX_RANK] = {};
  if (H5Pget_chunk(dcpl.id, H5S_MAX_RANK, chunk) != rank) throw ParseError(fname, 0, name, "chunks of another rank");
  for (int u = 0; u < rank; ++u) {
    if (chunk[u] == 0 || (maxdims[u] != H5S_UNLIMITED && chunk[u] > maxdims[u])) {
      throw ParseError(fname, 0, name,
                       "chunks of " + std::to_string(chunk[u]) + " along axis " + std::to_string(u) +
                           " exceed the dataset's " + std::to_string(maxdims[u]));
    }
  }
  const double chunk_bytes = bytes(chunk);
  hsize_t chunks = 0;
  if (H5Dget_num_chunks(ds, space, &chunks) < 0) throw ParseError(fname, 0, name, "cannot read the chunk index");
  const unsigned all_skipped = (1U << std::min(filters, 31)) - 1U;  // the filter mask of a chunk stored raw
  // Each chunk's stored size against its shape; the first kCheckedChunks only, since libhdf5 1.10
  // finds the i-th chunk by walking its index (BROAD's datasets are one chunk each).
  constexpr hsize_t kCheckedChunks = 4096;
  for (hsize_t i = 0; i < std::min(chunks, kCheckedChunks); ++i) {
    hsize_t offset[H5S_MAX_RANK] = {};
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t size = 0;
    if (H5Dget_chunk_info(ds, space, i, offset, &mask, &addr, &size) < 0) {
      throw ParseError(fname, 0, name, "cannot read chunk " + std::to_string(i));
    }
    const bool raw = filters == 0 || (mask & all_skipped) == all_skipped;
    const double held = static_cast<double>(size);
    if (size > file_size || (raw ? held < chunk_bytes : chunk_bytes > kMaxInflation * held)) {
      throw ParseError(fname, 0, name,
                       "chunk " + std::to_string(i) + " is stored in " + std::to_string(size) + " bytes" +
                           (raw ? " uncompressed" : " compressed") + " for " +
                           std::to_string(static_cast<std::uint64_t>(chunk_bytes)) + " bytes of data");
    }
  }
}

std::vector<double> read_matrix(hid_t file, const std::string& fname, const char* name, std::size_t cols,
                                std::size_t& rows) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) {
    throw ParseError(fname, 0, name, std::string("dataset '") + name + "' is missing");
  }
  H5Handle ds{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) throw ParseError(fname, 0, name, "cannot open dataset");
  H5Handle space{H5Dget_space(ds.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  // The rank first: H5Sget_simple_extent_dims writes one extent per dimension, up to H5S_MAX_RANK.
  hsize_t dims[H5S_MAX_RANK] = {};
  if (rank >= 1 && rank <= 2 && H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0) {
    throw ParseError(fname, 0, name, "cannot read the dataset's shape");
  }
  const std::size_t c = rank == 1 ? 1 : static_cast<std::size_t>(dims[1]);
  if ((rank != 1 && rank != 2) || c != cols) {
    throw ParseError(fname, 0, name,
                     "expected shape N x " + std::to_string(cols) + ", got rank " + std::to_string(rank) + " with " +
                         std::to_string(c) + " columns");
  }
  rows = static_cast<std::size_t>(dims[0]);
  {
    // Numbers of at most 8 bytes (BROAD's are float64). A corrupt element size (1544 bytes, say)
    // made libhdf5 1.10 copy that much per value out of the shorter chunk it had decompressed.
    const H5Handle ftype{H5Dget_type(ds.id), H5Tclose};
    const H5T_class_t cls = H5Tget_class(ftype.id);
    const std::size_t size = H5Tget_size(ftype.id);
    if ((cls != H5T_FLOAT && cls != H5T_INTEGER) || size == 0 || size > 8) {
      const std::string kind = cls == H5T_FLOAT     ? "floats"
                               : cls == H5T_INTEGER ? "integers"
                               : cls == H5T_STRING
                                   ? "strings"
                                   : "values of HDF5 type class " + std::to_string(static_cast<int>(cls));
      throw ParseError(fname, 0, name,
                       "expected numbers (float64), got " + kind + " of " + std::to_string(size) + " bytes");
    }
  }
  check_storage(file, ds.id, space.id, fname, name);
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
  const int rank = H5Sget_simple_extent_ndims(space.id);
  hsize_t dims[H5S_MAX_RANK] = {};  // see read_matrix
  if (rank >= 1 && rank <= 2 && H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0) {
    throw ParseError(fname, 0, name, "cannot read the dataset's shape");
  }
  if (rank != 1 && !(rank == 2 && dims[1] == 1)) throw ParseError(fname, 0, name, "expected shape N");
  rows = static_cast<std::size_t>(dims[0]);
  H5Handle ftype{H5Dget_type(ds.id), H5Tclose};
  // An integer or enum; another class (a variable-length string, say) would be read as raw bytes,
  // and what libhdf5 allocates for variable-length data would never be freed.
  const H5T_class_t cls = H5Tget_class(ftype.id);
  if ((cls != H5T_INTEGER && cls != H5T_ENUM) || H5Tget_size(ftype.id) > 8) {
    throw ParseError(fname, 0, name, "expected an integer or enum dataset");
  }
  check_storage(file, ds.id, space.id, fname, name);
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

/// The trial in an open file; `fname` names it in errors and in Recording::source.
imu::Recording read_trial(hid_t file, const std::string& fname, const ReadOptions& options) {
  double rate = 0.0;
  {
    if (H5Aexists(file, "sampling_rate") <= 0) {
      throw ParseError(fname, 0, "sampling_rate", "root attribute 'sampling_rate' is missing");
    }
    H5Handle attr{H5Aopen(file, "sampling_rate", H5P_DEFAULT), H5Aclose};
    // One number: H5Aread writes every element of the attribute to `rate`.
    const H5Handle space{H5Aget_space(attr.id), H5Sclose};
    if (H5Sget_simple_extent_npoints(space.id) != 1) {
      throw ParseError(fname, 0, "sampling_rate", "expected one number");
    }
    if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &rate) < 0 || !(rate > 0) || !std::isfinite(rate)) {
      throw ParseError(fname, 0, "sampling_rate", "must be a finite number > 0");
    }
  }
  std::size_t n = 0;
  std::size_t n2 = 0;
  const auto gyr = read_matrix(file, fname, "imu_gyr", 3, n);
  const auto acc = read_matrix(file, fname, "imu_acc", 3, n2);
  if (n2 != n) throw ParseError(fname, 0, "imu_acc", "row count differs from imu_gyr");
  std::vector<double> mag;
  if (H5Lexists(file, "imu_mag", H5P_DEFAULT) > 0) {
    mag = read_matrix(file, fname, "imu_mag", 3, n2);
    if (n2 != n) throw ParseError(fname, 0, "imu_mag", "row count differs from imu_gyr");
  }
  std::vector<double> quat;
  std::vector<double> pos;
  std::vector<double> movement;
  if (H5Lexists(file, "opt_quat", H5P_DEFAULT) > 0) {
    quat = read_matrix(file, fname, "opt_quat", 4, n2);
    if (n2 != n) throw ParseError(fname, 0, "opt_quat", "row count differs from imu_gyr");
  }
  if (H5Lexists(file, "opt_pos", H5P_DEFAULT) > 0) {
    pos = read_matrix(file, fname, "opt_pos", 3, n2);
    if (n2 != n) throw ParseError(fname, 0, "opt_pos", "row count differs from imu_gyr");
  }
  if (H5Lexists(file, "movement", H5P_DEFAULT) > 0) {
    movement = read_mask(file, fname, "movement", n2);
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

}  // namespace

imu::Recording read_broad(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string fname = path.string();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by us, not printed
  const H5Handle file{H5Fopen(fname.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw IoError("cannot open '" + fname + "' as HDF5");
  return read_trial(file.id, fname, options);
}

imu::Recording read_broad(std::span<const std::byte> image, const std::string& name, const ReadOptions& options) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (image.empty()) throw IoError("cannot open '" + name + "' as HDF5: it is empty");
  // The core driver without a backing store, given the image (libhdf5 copies it). On open it
  // refuses a name that exists on disk, and takes two open files of one name for one file: each
  // image gets a name of its own under a folder that does not exist.
  static std::atomic<unsigned long long> images{0};
  const std::string h5name = "nav4d-hdf5-image.absent/" + std::to_string(images++);
  const H5Handle fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  void* bytes = const_cast<std::byte*>(image.data());
  if (fapl.id < 0 || H5Pset_fapl_core(fapl.id, 1 << 16, 0) < 0 || H5Pset_file_image(fapl.id, bytes, image.size()) < 0) {
    throw IoError("cannot open '" + name + "' as HDF5: libhdf5 refused the in-memory image");
  }
  const H5Handle file{H5Fopen(h5name.c_str(), H5F_ACC_RDONLY, fapl.id), H5Fclose};
  if (file.id < 0) throw IoError("cannot open '" + name + "' as HDF5");
  return read_trial(file.id, name, options);
}

}  // namespace nav4d::io
