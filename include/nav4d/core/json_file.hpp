/// @file
/// @brief JSON files: read with errors naming the file, written atomically. The one place every
/// module (scenarios, summaries, plans, perception files) reads and writes JSON through.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace nav4d {

/// Reads a JSON file. Throws IoError ("cannot open <what> '<file>'") if it cannot be opened,
/// ParseError naming the file if it is not JSON.
[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& file, const std::string& what = "file");

/// Writes JSON to a file atomically (`indent` spaces per level).
void write_json(const std::filesystem::path& file, const nlohmann::json& j, int indent = 2);

}  // namespace nav4d
