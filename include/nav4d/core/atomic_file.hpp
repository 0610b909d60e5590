/// @file
/// @brief Writes files atomically: a temporary name in the same folder, then rename.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>

namespace nav4d {

/// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. If write
/// throws or the stream fails, the temporary file is removed and `path` is left untouched.
/// Throws IoError naming the path on any failure.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary = false);

/// A file written piece by piece (a trajectory as it is estimated), atomically: the pieces go to a
/// temporary name next to `path`, and commit() renames it to `path`. Destroyed without commit()
/// (an exception unwinding the run), the temporary file is removed and `path` left untouched.
class AtomicFile {
 public:
  /// Opens the temporary file; throws IoError naming it if it cannot.
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();
  /// Appends text; throws IoError naming the file if the write fails (disk full).
  void write(const std::string& text);
  /// The temporary file's stream (commit() checks it).
  [[nodiscard]] std::ostream& stream() { return out_; }
  /// Flushes, closes and renames to the final name; throws IoError on failure (then nothing is
  /// left behind).
  void commit();
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Creates `dir` (and parents) if needed; throws IoError if that fails or it is not a folder.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace nav4d
