/// @file
/// @brief PNG decoding and encoding on libpng. libpng reports errors by longjmp: every call that
/// can fail runs in a small function below (`start_read`, `finish_read`, `write_all`) that holds
/// no object with a destructor, sets the jump target and returns false on an error, whose text the
/// error callback has kept; the C++ callers then throw.
#include "nav4d/image/png.hpp"

#include <png.h>

#include <array>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d::image {
namespace fs = std::filesystem;

namespace {

/// Where libpng's error text goes before the longjmp.
struct ErrorText {
  std::array<char, 200> text{};
};

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  auto* e = static_cast<ErrorText*>(png_get_error_ptr(png));
  std::snprintf(e->text.data(), e->text.size(), "%s", message != nullptr ? message : "libpng error");
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}  // ancillary-chunk complaints: the pixels are fine

struct MemoryInput {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t at;
};

void read_from_memory(png_structp png, png_bytep out, png_size_t n) {
  auto* in = static_cast<MemoryInput*>(png_get_io_ptr(png));
  if (n > in->size - in->at) png_error(png, "the file ends early (truncated)");
  std::memcpy(out, in->data + in->at, n);
  in->at += n;
}

/// The decoded layout after the transforms.
struct Layout {
  png_uint_32 width = 0, height = 0;
  int channels = 0, bit_depth = 0, interlace = 0;
  std::size_t row_bytes = 0;
};

/// Reads the header and sets the transforms of `pixels`; false on a libpng error.
bool start_read(png_structp png, png_infop info, PngPixels pixels, Layout& out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  const bool keep_alpha = pixels == PngPixels::kAsStored;
  const bool keep_16 = pixels == PngPixels::kGrayAnyDepth || pixels == PngPixels::kAsStored;
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS) != 0) {
    if (keep_alpha) png_set_tRNS_to_alpha(png);
  }
  if (!keep_alpha) png_set_strip_alpha(png);
  if (depth == 16) {
    if (keep_16)
      png_set_swap(png);  // PNG stores 16-bit samples big-endian
    else
      png_set_strip_16(png);
  }
  const bool colour = (type & PNG_COLOR_MASK_COLOR) != 0;
  const bool has_alpha = (type & PNG_COLOR_MASK_ALPHA) != 0 || png_get_valid(png, info, PNG_INFO_tRNS) != 0;
  switch (pixels) {
    case PngPixels::kBgr8:
      if (!colour) png_set_gray_to_rgb(png);
      png_set_bgr(png);
      break;
    case PngPixels::kGray8:
    case PngPixels::kGrayAnyDepth:
      if (colour) png_set_rgb_to_gray_fixed(png, 1, 29900, 58700);  // 0.299 R + 0.587 G + 0.114 B
      break;
    case PngPixels::kAsStored:
      if (!colour && has_alpha) png_set_gray_to_rgb(png);  // grey + alpha as BGRA
      if (colour || has_alpha) png_set_bgr(png);
      break;
  }
  out.interlace = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out.width = png_get_image_width(png, info);
  out.height = png_get_image_height(png, info);
  out.channels = png_get_channels(png, info);
  out.bit_depth = png_get_bit_depth(png, info);
  out.row_bytes = png_get_rowbytes(png, info);
  return true;
}

/// Decodes every row (all interlace passes) and the trailing chunks; false on a libpng error.
bool finish_read(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

/// libpng's read (kWrite false) or write structs, destroyed with this.
template <bool kWrite>
struct PngStructs {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngStructs(const PngStructs&) = delete;
  PngStructs& operator=(const PngStructs&) = delete;
  explicit PngStructs(ErrorText& e) {
    png = kWrite ? png_create_write_struct(PNG_LIBPNG_VER_STRING, &e, on_error, on_warning)
                 : png_create_read_struct(PNG_LIBPNG_VER_STRING, &e, on_error, on_warning);
    if (png != nullptr) info = png_create_info_struct(png);
  }
  ~PngStructs() {
    png_infopp i = info != nullptr ? &info : nullptr;
    if constexpr (kWrite) {
      png_destroy_write_struct(&png, i);
    } else {
      png_destroy_read_struct(&png, i, nullptr);
    }
  }
};
using ReadStructs = PngStructs<false>;
using WriteStructs = PngStructs<true>;

/// The encoder's output: a buffer grown by the write callback, which must not throw through
/// libpng (a failed allocation becomes a libpng error).
struct MemoryOutput {
  std::vector<std::uint8_t>* bytes;
};

void write_to_memory(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<MemoryOutput*>(png_get_io_ptr(png));
  try {
    out->bytes->insert(out->bytes->end(), data, data + n);
  } catch (...) {
    png_error(png, "out of memory for the encoded image");
  }
}

void flush_memory(png_structp) {}

struct WriteJob {
  png_uint_32 width, height;
  int bit_depth, color_type;
  bool bgr, swap;
  png_bytepp rows;
  int filter;
};

bool write_all(png_structp png, png_infop info, const WriteJob& job) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, job.width, job.height, job.bit_depth, job.color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, job.filter);
  png_write_info(png, info);
  if (job.bgr) png_set_bgr(png);
  if (job.swap) png_set_swap(png);
  png_write_image(png, job.rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

cv::Mat decode_png(std::span<const std::uint8_t> bytes, PngPixels pixels, const std::string& name) {
  constexpr std::size_t kSignature = 8;
  if (bytes.size() < kSignature || png_sig_cmp(bytes.data(), 0, kSignature) != 0) {
    throw IoError("cannot decode '" + name +
                  "': not a PNG file (its first 8 bytes are not the PNG signature; nav4d reads PNG images)");
  }
  ErrorText error;
  ReadStructs s(error);
  if (s.png == nullptr || s.info == nullptr) throw IoError("cannot decode '" + name + "': libpng could not start");
  MemoryInput in{bytes.data(), bytes.size(), 0};
  png_set_read_fn(s.png, &in, read_from_memory);
  const auto failed = [&] { return IoError("cannot decode '" + name + "' as PNG: " + error.text.data()); };
  Layout l;
  if (!start_read(s.png, s.info, pixels, l)) throw failed();
  const std::size_t total = l.row_bytes * l.height;
  if (l.width == 0 || l.height == 0 || total / l.height != l.row_bytes) throw failed();
  if (total > kMaxPngBytes || total / 1100 > bytes.size()) {
    throw IoError("cannot decode '" + name + "' as PNG: its header claims " + std::to_string(l.width) + "x" +
                  std::to_string(l.height) + " pixels (" + std::to_string(total) + " bytes decoded), more than " +
                  (total > kMaxPngBytes
                       ? "nav4d decodes (1 GiB)"
                       : "a file of " + std::to_string(bytes.size()) + " bytes can hold: damaged or truncated"));
  }
  if (l.width > static_cast<png_uint_32>(std::numeric_limits<int>::max()) ||
      l.height > static_cast<png_uint_32>(std::numeric_limits<int>::max())) {
    throw failed();
  }
  const int depth = l.bit_depth == 16 ? CV_16U : CV_8U;
  cv::Mat image(static_cast<int>(l.height), static_cast<int>(l.width), CV_MAKETYPE(depth, l.channels));
  std::vector<png_bytep> rows(l.height);
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = image.ptr<png_byte>(static_cast<int>(y));
  if (!finish_read(s.png, s.info, rows.data())) throw failed();
  return image;
}

cv::Mat read_png(const fs::path& file, PngPixels pixels, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw IoError(what + " '" + file.string() + "' does not exist");
  if (fs::is_directory(file, ec)) throw IoError(what + " '" + file.string() + "' is a directory, not a PNG file");
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw IoError("cannot open " + what + " '" + file.string() + "'");
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError("cannot read " + what + " '" + file.string() + "'");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    throw IoError("cannot read " + what + " '" + file.string() + "'");
  }
  try {
    return decode_png(bytes, pixels, file.string());
  } catch (const IoError& e) {
    throw IoError(what + ": " + e.what());
  }
}

std::vector<std::uint8_t> encode_png(const cv::Mat& image, PngFilter filter) {
  if (image.empty()) throw InvalidArgument("cannot encode an empty image as PNG");
  int color_type = 0;
  switch (image.type()) {
    case CV_8UC1:
    case CV_16UC1: color_type = PNG_COLOR_TYPE_GRAY; break;
    case CV_8UC3: color_type = PNG_COLOR_TYPE_RGB; break;
    case CV_8UC4: color_type = PNG_COLOR_TYPE_RGB_ALPHA; break;
    default:
      throw InvalidArgument("PNG images are 8-bit with 1, 3 or 4 channels or 16-bit grey; got OpenCV type " +
                            std::to_string(image.type()) + " (depth " + std::to_string(image.depth()) + ", " +
                            std::to_string(image.channels()) + " channels)");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));  // libpng reads only
  }
  std::vector<std::uint8_t> bytes;
  bytes.reserve(image.total() * image.elemSize() / 2 + 1024);
  ErrorText error;
  WriteStructs s(error);
  if (s.png == nullptr || s.info == nullptr) throw IoError("cannot encode a PNG: libpng could not start");
  MemoryOutput out{&bytes};
  png_set_write_fn(s.png, &out, write_to_memory, flush_memory);
  const WriteJob job{static_cast<png_uint_32>(image.cols),
                     static_cast<png_uint_32>(image.rows),
                     image.depth() == CV_16U ? 16 : 8,
                     color_type,
                     image.channels() >= 3,
                     image.depth() == CV_16U,
                     rows.data(),
                     filter == PngFilter::kNone ? PNG_FILTER_NONE : PNG_FILTER_SUB};
  if (!write_all(s.png, s.info, job)) throw IoError(std::string("cannot encode a PNG: ") + error.text.data());
  return bytes;
}

void write_png(const fs::path& file, const cv::Mat& image, PngFilter filter) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encode_png(image, filter);
  } catch (const Error& e) {
    throw IoError("cannot write '" + file.string() + "': " + e.what());
  }
  write_file_atomically(
      file,
      [&](std::ostream& os) {
        os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      },
      true);
}

}  // namespace nav4d::image
