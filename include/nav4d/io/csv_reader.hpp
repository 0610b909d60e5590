/// @file
/// @brief Line-oriented reader for comma-separated data files that keeps file:line for errors.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace nav4d::io {

/// Reads a text file line by line (through a 1 MiB buffer); blank lines are skipped. Throws
/// IoError if it cannot open or read the file.
class LineReader {
 public:
  explicit LineReader(const std::filesystem::path& path);
  /// Next non-blank line (CR stripped); false at the end.
  bool next(std::string& line);
  [[nodiscard]] std::size_t line_number() const { return line_no_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  /// Size of the file in bytes (to reserve: rows <= size / shortest row).
  [[nodiscard]] std::uintmax_t size_bytes() const { return size_; }
  /// Bytes of the file consumed so far (up to the end of the last line returned).
  [[nodiscard]] std::uintmax_t bytes_consumed() const { return read_ - (buf_.size() - pos_); }

 private:
  /// Moves the unread rest to the front of the buffer and appends the next block; false at EOF.
  bool refill();
  std::ifstream in_;
  std::string name_;
  std::uintmax_t size_ = 0;
  std::uintmax_t read_ = 0;  ///< bytes read into the buffer so far
  std::size_t line_no_ = 0;
  std::string buf_;
  std::size_t pos_ = 0;
  bool eof_ = false;
};

/// Fields of one CSV line with checked numeric access; errors name file:line and the field.
/// The row views `line` and `reader`: both must outlive it.
class CsvRow {
 public:
  CsvRow(const LineReader& reader, std::string_view line, char sep = ',');
  [[nodiscard]] std::size_t size() const { return fields_.size(); }
  /// Throws ParseError unless the row has at least `n` fields.
  void require_fields(std::size_t n, std::string_view what) const;
  /// Finite double of field i; ParseError naming `field_name` otherwise.
  [[nodiscard]] double number(std::size_t i, std::string_view field_name) const;
  /// Integer nanoseconds of field i (integer text, or a float in scientific notation).
  [[nodiscard]] std::int64_t stamp_ns(std::size_t i, std::string_view field_name, bool* was_float = nullptr) const;
  [[nodiscard]] std::string_view field(std::size_t i) const { return fields_[i]; }

 private:
  [[noreturn]] void fail(std::string_view field_name, const std::string& msg) const;
  const LineReader* reader_;
  std::size_t line_;
  std::vector<std::string_view> fields_;
};

}  // namespace nav4d::io
