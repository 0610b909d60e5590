/// @file
/// @brief Typed errors.
#include "nav4d/core/error.hpp"

#include <sstream>

namespace nav4d {
namespace {
std::string parse_message(const std::string& file, std::size_t line, const std::string& field,
                          const std::string& message) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line;
  os << ": ";
  if (!field.empty()) os << "field '" << field << "': ";
  os << message;
  return os.str();
}
}  // namespace

ParseError::ParseError(std::string file, std::size_t line, std::string field, const std::string& message)
    : Error(parse_message(file, line, field, message)), file_(std::move(file)), line_(line), field_(std::move(field)) {}

namespace detail {
void assert_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << "nav4d internal error at " << file << ':' << line << ": " << expr << " failed: " << msg;
  throw std::logic_error(os.str());
}
}  // namespace detail
}  // namespace nav4d
