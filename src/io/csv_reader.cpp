/// @file
/// @brief CSV line reader with file:line errors.
#include "nav4d/io/csv_reader.hpp"

#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::io {

LineReader::LineReader(const std::filesystem::path& path) : in_(path), name_(path.string()) {
  if (!in_) throw IoError("cannot open '" + name_ + "' for reading");
}

bool LineReader::next(std::string& line) {
  while (std::getline(in_, line)) {
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) return true;
  }
  return false;
}

CsvRow::CsvRow(const LineReader& reader, const std::string& line, char sep)
    : file_(reader.name()), line_(reader.line_number()), text_(line) {
  fields_ = split(text_, sep);
}

void CsvRow::fail(std::string_view field_name, const std::string& msg) const {
  throw ParseError(file_, line_, std::string(field_name), msg);
}

void CsvRow::require_fields(std::size_t n, std::string_view what) const {
  if (fields_.size() < n) {
    fail("", "expected " + std::to_string(n) + " comma-separated fields (" + std::string(what) +
                 "), got " + std::to_string(fields_.size()));
  }
}

double CsvRow::number(std::size_t i, std::string_view field_name) const {
  if (i >= fields_.size()) fail(field_name, "missing");
  const auto v = parse_double(fields_[i]);
  if (!v) {
    const std::string raw(trim(fields_[i]));
    fail(field_name, "value '" + raw + "' is not a finite number");
  }
  return *v;
}

std::int64_t CsvRow::stamp_ns(std::size_t i, std::string_view field_name, bool* was_float) const {
  if (i >= fields_.size()) fail(field_name, "missing");
  if (const auto v = parse_int64(fields_[i])) {
    if (*v < 0) fail(field_name, "timestamp " + std::to_string(*v) + " must be >= 0");
    if (was_float) *was_float = false;
    return *v;
  }
  const auto d = parse_double(fields_[i]);
  if (!d || *d < 0 || *d > 9.2e18) {
    fail(field_name, "value '" + std::string(trim(fields_[i])) +
                         "' is not a timestamp in nanoseconds (non-negative integer)");
  }
  if (was_float) *was_float = true;
  return static_cast<std::int64_t>(std::llround(*d));
}

}  // namespace nav4d::io
