/// @file
/// @brief JSON files.
#include "nav4d/core/json_file.hpp"

#include <fstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d {

nlohmann::json read_json(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open " + what + " '" + file.string() + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number out of range
    throw ParseError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
}

void write_json(const std::filesystem::path& file, const nlohmann::json& j, int indent) {
  write_file_atomically(file, [&](std::ostream& os) { os << j.dump(indent) << '\n'; });
}

}  // namespace nav4d
