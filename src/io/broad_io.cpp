/// @file
/// @brief BROAD benchmark trials (HDF5, libhdf5 C API).
#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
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

/// A dataset of N rows, opened and checked (shape, element type, storage) before anything of it is
/// read; its rows are read by ranges (hyperslabs), so a long trial never needs to be in memory.
class Rows {
 public:
  /// N x cols numbers (float or integer, at most 8 bytes; read as float64), or with `mask` an
  /// N-vector of integers or enums (read in their own native type).
  Rows(hid_t file, const std::string& fname, const char* name, std::size_t cols, bool mask = false)
      : ds_{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose}, fname_(fname), name_(name), cols_(cols) {
    if (ds_.id < 0) throw ParseError(fname, 0, name, "cannot open dataset");
    space_.id = H5Dget_space(ds_.id);
    const int rank = H5Sget_simple_extent_ndims(space_.id);
    // The rank first: H5Sget_simple_extent_dims writes one extent per dimension, up to H5S_MAX_RANK.
    hsize_t dims[H5S_MAX_RANK] = {};
    if (rank >= 1 && rank <= 2 && H5Sget_simple_extent_dims(space_.id, dims, nullptr) < 0) {
      throw ParseError(fname, 0, name, "cannot read the dataset's shape");
    }
    rank_ = rank;
    const std::size_t c = rank == 1 ? 1 : static_cast<std::size_t>(dims[1]);
    if (mask) {
      if (rank != 1 && !(rank == 2 && dims[1] == 1)) throw ParseError(fname, 0, name, "expected shape N");
    } else if ((rank != 1 && rank != 2) || c != cols) {
      throw ParseError(fname, 0, name,
                       "expected shape N x " + std::to_string(cols) + ", got rank " + std::to_string(rank) + " with " +
                           std::to_string(c) + " columns");
    }
    rows_ = static_cast<std::size_t>(dims[0]);
    const H5Handle ftype{H5Dget_type(ds_.id), H5Tclose};
    const H5T_class_t cls = H5Tget_class(ftype.id);
    const std::size_t size = H5Tget_size(ftype.id);
    if (mask) {
      // An integer or enum; another class (a variable-length string, say) would be read as raw
      // bytes, and what libhdf5 allocates for variable-length data would never be freed.
      if ((cls != H5T_INTEGER && cls != H5T_ENUM) || size > 8) {
        throw ParseError(fname, 0, name, "expected an integer or enum dataset");
      }
    } else if ((cls != H5T_FLOAT && cls != H5T_INTEGER) || size == 0 || size > 8) {
      // Numbers of at most 8 bytes (BROAD's are float64). A corrupt element size (1544 bytes, say)
      // made libhdf5 1.10 copy that much per value out of the shorter chunk it had decompressed.
      const std::string kind = cls == H5T_FLOAT     ? "floats"
                               : cls == H5T_INTEGER ? "integers"
                               : cls == H5T_STRING
                                   ? "strings"
                                   : "values of HDF5 type class " + std::to_string(static_cast<int>(cls));
      throw ParseError(fname, 0, name,
                       "expected numbers (float64), got " + kind + " of " + std::to_string(size) + " bytes");
    }
    check_storage(file, ds_.id, space_.id, fname, name);
    if (mask) {
      mtype_.id = H5Tget_native_type(ftype.id, H5T_DIR_ASCEND);
      mask_size_ = H5Tget_size(mtype_.id);
      if (mask_size_ != 1 && mask_size_ != 2 && mask_size_ != 4 && mask_size_ != 8) {
        throw ParseError(fname, 0, name, "unsupported element size");
      }
    }
  }
  Rows(const Rows&) = delete;
  Rows& operator=(const Rows&) = delete;

  [[nodiscard]] std::size_t rows() const { return rows_; }

  /// Rows [first, first + count) as float64, row-major (count x cols).
  [[nodiscard]] std::vector<double> read(std::size_t first, std::size_t count) const {
    std::vector<double> out(count * cols_);
    read_into(first, count, H5T_NATIVE_DOUBLE, out.data());
    return out;
  }

  /// Mask rows [first, first + count) as numbers.
  [[nodiscard]] std::vector<double> read_mask(std::size_t first, std::size_t count) const {
    std::vector<unsigned char> raw(count * mask_size_);
    read_into(first, count, mtype_.id, raw.data());
    std::vector<double> out(count);
    for (std::size_t i = 0; i < count; ++i) {
      long long v = 0;
      switch (mask_size_) {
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

 private:
  void read_into(std::size_t first, std::size_t count, hid_t mem_type, void* buffer) const {
    if (count == 0) return;
    const hsize_t start[2] = {static_cast<hsize_t>(first), 0};
    const hsize_t extent[2] = {static_cast<hsize_t>(count), rank_ == 2 ? static_cast<hsize_t>(cols_) : 1};
    const H5Handle file_space{H5Scopy(space_.id), H5Sclose};
    const H5Handle mem_space{H5Screate_simple(rank_, extent, nullptr), H5Sclose};
    if (file_space.id < 0 || mem_space.id < 0 ||
        H5Sselect_hyperslab(file_space.id, H5S_SELECT_SET, start, nullptr, extent, nullptr) < 0 ||
        H5Dread(ds_.id, mem_type, mem_space.id, file_space.id, H5P_DEFAULT, buffer) < 0) {
      throw ParseError(fname_, first + 1, name_,
                       std::string("cannot read rows ") + std::to_string(first) + " to " +
                           std::to_string(first + count - 1) + (mem_type == H5T_NATIVE_DOUBLE ? " as float64" : ""));
    }
  }

  H5Handle ds_;
  H5Handle space_{-1, H5Sclose};
  H5Handle mtype_{-1, H5Tclose};
  std::string fname_, name_;
  std::size_t cols_, rows_ = 0, mask_size_ = 0;
  int rank_ = 0;
};

/// The trial's sample rate: the root attribute sampling_rate.
double sampling_rate(hid_t file, const std::string& fname) {
  if (H5Aexists(file, "sampling_rate") <= 0) {
    throw ParseError(fname, 0, "sampling_rate", "root attribute 'sampling_rate' is missing");
  }
  H5Handle attr{H5Aopen(file, "sampling_rate", H5P_DEFAULT), H5Aclose};
  // One number: H5Aread writes every element of the attribute to `rate`.
  const H5Handle space{H5Aget_space(attr.id), H5Sclose};
  if (H5Sget_simple_extent_npoints(space.id) != 1) throw ParseError(fname, 0, "sampling_rate", "expected one number");
  double rate = 0.0;
  if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &rate) < 0 || !(rate > 0) || !std::isfinite(rate)) {
    throw ParseError(fname, 0, "sampling_rate", "must be a finite number > 0");
  }
  return rate;
}

}  // namespace

/// The trial's datasets, opened and checked at construction, read chunk by chunk.
struct BroadSource::Impl {
  H5Handle fapl{-1, H5Pclose};
  H5Handle file{-1, H5Fclose};
  std::string fname;
  ReadOptions options;
  std::size_t chunk_samples;
  double rate = 0.0;
  std::optional<Rows> gyr, acc, mag, quat, pos, movement;
  std::size_t n = 0, at = 0;  ///< rows in all, rows given out
  imu::Recording info, work;
  bool head_done = false;
  detail::ChunkCheck check;

  Impl(std::string name, const ReadOptions& o, std::size_t chunk)
      : fname(std::move(name)), options(o), chunk_samples(chunk) {}

  void open() {
    rate = sampling_rate(file.id, fname);
    const auto optional = [&](std::optional<Rows>& r, const char* name, std::size_t cols, bool mask = false) {
      if (H5Lexists(file.id, name, H5P_DEFAULT) <= 0) return;
      r.emplace(file.id, fname, name, cols, mask);
      if (r->rows() != n) throw ParseError(fname, 0, name, "row count differs from imu_gyr");
    };
    for (const char* name : {"imu_gyr", "imu_acc"}) {
      if (H5Lexists(file.id, name, H5P_DEFAULT) <= 0) {
        throw ParseError(fname, 0, name, std::string("dataset '") + name + "' is missing");
      }
    }
    gyr.emplace(file.id, fname, "imu_gyr", 3);
    n = gyr->rows();
    optional(acc, "imu_acc", 3);
    optional(mag, "imu_mag", 3);
    optional(quat, "opt_quat", 4);
    optional(pos, "opt_pos", 3);
    optional(movement, "movement", 1, true);
    info.source = fname;
    info.format = imu::RecordingFormat::kBroad;
    info.truth_frame = WorldFrame::kEnu;
  }

  bool next(imu::Recording& chunk) {
    chunk = imu::Recording{};
    chunk.source = info.source;
    chunk.format = info.format;
    chunk.truth_frame = info.truth_frame;
    const std::size_t count = std::min(chunk_samples, n - at);
    if (head_done && count == 0) return false;
    const auto g = gyr->read(at, count), a = acc->read(at, count);
    const auto m = mag ? mag->read(at, count) : std::vector<double>{};
    const auto q = quat ? quat->read(at, count) : std::vector<double>{};
    const auto p = pos ? pos->read(at, count) : std::vector<double>{};
    const auto mv = movement ? movement->read_mask(at, count) : std::vector<double>{};
    const std::size_t kept = work.imu.empty() ? 0 : 1;  // the previous chunk's last sample
    chunk.imu.reserve(count);
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = at + k;
      imu::ImuSample s;
      s.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(i) * 1e9 / rate));
      s.gyro_radps = {g[3 * k], g[3 * k + 1], g[3 * k + 2]};
      s.accel_mps2 = {a[3 * k], a[3 * k + 1], a[3 * k + 2]};
      if (!s.gyro_radps.allFinite() || !s.accel_mps2.allFinite()) {
        throw ParseError(fname, i + 1, "imu_gyr/imu_acc", "row " + std::to_string(i) + " is not finite (NaN or inf)");
      }
      const std::size_t before = work.imu.size();
      detail::append_imu(work, s, fname, i + 1, options.drop_exact_duplicates);
      if (work.imu.size() == before) continue;  // an exact duplicate, dropped and counted
      if (mag) {
        const Eigen::Vector3d f(m[3 * k], m[3 * k + 1], m[3 * k + 2]);
        if (!f.allFinite()) throw ParseError(fname, i + 1, "imu_mag", "row is not finite");
        chunk.mag.push_back({s.t_ns, f});
      }
      if (quat) {
        imu::TruthSample t;
        t.t_ns = s.t_ns;
        const Eigen::Vector4d v(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
        t.orientation_valid = v.allFinite() && std::abs(v.norm() - 1.0) < 1e-3;
        if (t.orientation_valid) t.q_world_body = Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized();
        if (pos) {
          t.p_world = {p[3 * k], p[3 * k + 1], p[3 * k + 2]};
          t.position_valid = t.p_world.allFinite();
          if (!t.position_valid) t.p_world.setZero();
        } else {
          t.position_valid = false;
        }
        t.scored = !movement || mv[k] == 1.0;
        chunk.truth.push_back(t);
      }
    }
    at += count;
    detail::hand_on(work.imu, kept, chunk.imu);
    chunk.repairs = work.repairs;
    work.repairs = {};
    // (A later chunk of exact duplicates only is empty, not the end.)
    if (head_done && chunk.imu.empty() && at < n) {
      detail::add_repairs(info.repairs, chunk.repairs);
      return next(chunk);
    }
    return detail::check_next_chunk(chunk, fname, head_done, check, info);
  }
};

BroadSource::BroadSource(const std::filesystem::path& path, const ReadOptions& options, std::size_t chunk_samples)
    : impl_(std::make_unique<Impl>(path.string(), options, std::max<std::size_t>(2, chunk_samples))) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by us, not printed
  impl_->file.id = H5Fopen(impl_->fname.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (impl_->file.id < 0) throw IoError("cannot open '" + impl_->fname + "' as HDF5");
  impl_->open();
}

BroadSource::BroadSource(std::span<const std::byte> image, const std::string& name, const ReadOptions& options,
                         std::size_t chunk_samples)
    : impl_(std::make_unique<Impl>(name, options, std::max<std::size_t>(2, chunk_samples))) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (image.empty()) throw IoError("cannot open '" + name + "' as HDF5: it is empty");
  // The core driver without a backing store, given the image (libhdf5 copies it). On open it
  // refuses a name that exists on disk, and takes two open files of one name for one file: each
  // image gets a name of its own under a folder that does not exist.
  static std::atomic<unsigned long long> images{0};
  const std::string h5name = "nav4d-hdf5-image.absent/" + std::to_string(images++);
  impl_->fapl.id = H5Pcreate(H5P_FILE_ACCESS);
  void* bytes = const_cast<std::byte*>(image.data());
  if (impl_->fapl.id < 0 || H5Pset_fapl_core(impl_->fapl.id, 1 << 16, 0) < 0 ||
      H5Pset_file_image(impl_->fapl.id, bytes, image.size()) < 0) {
    throw IoError("cannot open '" + name + "' as HDF5: libhdf5 refused the in-memory image");
  }
  impl_->file.id = H5Fopen(h5name.c_str(), H5F_ACC_RDONLY, impl_->fapl.id);
  if (impl_->file.id < 0) throw IoError("cannot open '" + name + "' as HDF5");
  impl_->open();
}

BroadSource::~BroadSource() = default;
bool BroadSource::next(imu::Recording& chunk) { return impl_->next(chunk); }
const imu::Recording& BroadSource::info() const { return impl_->info; }
double BroadSource::progress() const {
  return impl_->n == 0 ? 1.0 : static_cast<double>(impl_->at) / static_cast<double>(impl_->n);
}

imu::Recording read_broad(const std::filesystem::path& path, const ReadOptions& options) {
  BroadSource source(path, options, std::numeric_limits<std::size_t>::max() / 2);
  return imu::read_all(source);
}

imu::Recording read_broad(std::span<const std::byte> image, const std::string& name, const ReadOptions& options) {
  BroadSource source(image, name, options, std::numeric_limits<std::size_t>::max() / 2);
  return imu::read_all(source);
}

}  // namespace nav4d::io
