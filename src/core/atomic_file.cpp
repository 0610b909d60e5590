/// @file
/// @brief Atomic file writing.
#include "nav4d/core/atomic_file.hpp"

#include <fstream>
#include <system_error>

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
  std::filesystem::path tmp = path;
  tmp += ".tmp-nav4d";
  {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw IoError("cannot open '" + tmp.string() + "' for writing");
    try {
      write(out);
      out.flush();
      if (!out) throw IoError("write to '" + tmp.string() + "' failed (disk full?)");
    } catch (...) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw IoError("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
  }
}

}  // namespace nav4d
