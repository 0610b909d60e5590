/// @file
/// @brief The typed errors every nav4d module throws; apps map them to exit codes.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace nav4d {

/// Base of every error nav4d throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A caller passed a value outside a function's domain. The message names the parameter, the
/// value and the allowed range.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A speed reached or passed the speed of light c, where the Lorentz factor is undefined.
class SuperluminalError : public InvalidArgument {
 public:
  SuperluminalError(const std::string& message, double speed, double c)
      : InvalidArgument(message), speed_(speed), c_(c) {}
  [[nodiscard]] double speed() const noexcept { return speed_; }
  [[nodiscard]] double c() const noexcept { return c_; }

 private:
  double speed_;
  double c_;
};

/// A data file could not be parsed. what() reads "file:line: field 'name': message".
class ParseError : public Error {
 public:
  ParseError(std::string file, std::size_t line, std::string field, const std::string& message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string field_;
};

/// A data file parsed, but a value in it is out of range or inconsistent with the others (the
/// message names the file and the field). The file's counterpart of InvalidArgument: data, not
/// a caller's mistake.
class DataError : public Error {
 public:
  using Error::Error;
};

/// A file or folder could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

/// The computation ran but could not produce a result for a reason the user must know
/// (for example, no path exists).
class NoResult : public Error {
 public:
  using Error::Error;
};

}  // namespace nav4d

/// Internal invariant check, active in every build: a violated invariant is a nav4d bug.
#define NAV4D_ASSERT(expr, msg)                                                    \
  do {                                                                             \
    if (!(expr)) ::nav4d::detail::assert_failed(#expr, __FILE__, __LINE__, (msg)); \
  } while (false)

namespace nav4d::detail {
[[noreturn]] void assert_failed(const char* expr, const char* file, int line, const std::string& msg);
}  // namespace nav4d::detail
