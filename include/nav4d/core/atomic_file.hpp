/// @file
/// @brief Writes files atomically: a temporary name in the same folder, then rename.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace nav4d {

/// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. If write
/// throws or the stream fails, the temporary file is removed and `path` is left untouched.
/// Throws IoError naming the path on any failure.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary = false);

/// Creates `dir` (and parents) if needed; throws IoError if that fails or it is not a folder.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace nav4d
