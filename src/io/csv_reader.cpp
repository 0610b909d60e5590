/// @file
/// @brief CSV line reader with file:line errors.
#include "nav4d/io/csv_reader.hpp"

#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::io {

namespace {
constexpr std::size_t kBlock = std::size_t{1} << 20;
}  // namespace

LineReader::LineReader(const std::filesystem::path& path) : in_(path, std::ios::binary), name_(path.string()) {
  if (!in_) throw IoError("cannot open '" + name_ + "' for reading");
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  if (ec) size_ = 0;
}

bool LineReader::refill() {
  if (eof_) return false;
  buf_.erase(0, pos_);
  pos_ = 0;
  const std::size_t old = buf_.size();
  buf_.resize(old + kBlock);
  in_.read(buf_.data() + old, static_cast<std::streamsize>(kBlock));
  const auto got = static_cast<std::size_t>(in_.gcount());
  buf_.resize(old + got);
  read_ += got;
  if (in_.bad()) throw IoError("error reading '" + name_ + "' after line " + std::to_string(line_no_));
  if (got < kBlock) eof_ = true;
  return got > 0;
}

bool LineReader::next(std::string& line) {
  while (true) {
    std::size_t nl = buf_.find('\n', pos_);
    while (nl == std::string::npos) {
      const std::size_t scanned = buf_.size() - pos_;  // already searched; refill moves it to 0
      if (!refill()) break;
      nl = buf_.find('\n', scanned);
    }
    if (nl == std::string::npos && pos_ >= buf_.size()) return false;
    const std::size_t end = nl == std::string::npos ? buf_.size() : nl;
    line.assign(buf_, pos_, end - pos_);
    pos_ = nl == std::string::npos ? buf_.size() : nl + 1;
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) return true;
  }
}

CsvRow::CsvRow(const LineReader& reader, std::string_view line, char sep)
    : reader_(&reader), line_(reader.line_number()), fields_(split(line, sep)) {}

void CsvRow::fail(std::string_view field_name, const std::string& msg) const {
  throw ParseError(reader_->name(), line_, std::string(field_name), msg);
}

void CsvRow::require_fields(std::size_t n, std::string_view what) const {
  if (fields_.size() < n) {
    fail("", "expected " + std::to_string(n) + " comma-separated fields (" + std::string(what) + "), got " +
                 std::to_string(fields_.size()));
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
    fail(field_name,
         "value '" + std::string(trim(fields_[i])) + "' is not a timestamp in nanoseconds (non-negative integer)");
  }
  if (was_float) *was_float = true;
  return static_cast<std::int64_t>(std::llround(*d));
}

}  // namespace nav4d::io
