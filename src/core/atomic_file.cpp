/// @file
/// @brief Atomic file writing.
#include "nav4d/core/atomic_file.hpp"

#include <fstream>
#include <system_error>
#include <utility>

#include "nav4d/core/error.hpp"

namespace nav4d {

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw IoError("cannot create output folder '" + dir.string() + "'" +
                  (ec ? ": " + ec.message() : std::string(": exists and is not a folder")));
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  AtomicFile file(path, binary);  // removed again if write throws
  write(file.stream());
  file.commit();
}

AtomicFile::AtomicFile(std::filesystem::path path, bool binary) : path_(std::move(path)), tmp_(path_) {
  tmp_ += ".tmp-nav4d";
  out_.open(tmp_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!out_) throw IoError("cannot open '" + tmp_.string() + "' for writing");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(tmp_, ignored);
}

void AtomicFile::write(const std::string& text) {
  out_ << text;
  if (!out_) throw IoError("write to '" + tmp_.string() + "' failed (disk full?)");
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw IoError("write to '" + tmp_.string() + "' failed (disk full?)");
  out_.close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
    throw IoError("cannot rename '" + tmp_.string() + "' to '" + path_.string() + "': " + ec.message());
  }
  committed_ = true;
}

}  // namespace nav4d
