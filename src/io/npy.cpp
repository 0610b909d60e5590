/// @file
/// @brief The .npy reader.
#include "npy.hpp"

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "nav4d/core/error.hpp"

namespace nav4d::io::detail {
namespace {

/// The text after `'key':` up to the next top-level comma or closing brace, trimmed.
std::string dict_value(const std::string& header, const std::string& key, const std::string& name) {
  const std::string k = "'" + key + "'";
  const std::size_t at = header.find(k);
  if (at == std::string::npos) throw ParseError(name, 0, key, "the .npy header has no '" + key + "'");
  std::size_t p = header.find(':', at + k.size());
  if (p == std::string::npos) throw ParseError(name, 0, key, "malformed .npy header: " + header);
  ++p;
  int depth = 0;
  std::size_t e = p;
  for (; e < header.size(); ++e) {
    const char ch = header[e];
    if (ch == '(') ++depth;
    if (ch == ')') --depth;
    if (depth == 0 && (ch == ',' || ch == '}')) break;
  }
  std::string v = header.substr(p, e - p);
  const auto first = v.find_first_not_of(" \t");
  const auto last = v.find_last_not_of(" \t");
  return first == std::string::npos ? std::string() : v.substr(first, last - first + 1);
}

}  // namespace

NpyArray parse_npy(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    throw ParseError(name, 0, "magic", "not a NumPy .npy file (no \\x93NUMPY magic)");
  }
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, header_at = 0;
  if (major == 1) {
    header_len =
        static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    header_at = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw ParseError(name, 0, "header", "truncated .npy header");
    for (int i = 3; i >= 0; --i)
      header_len = (header_len << 8) | static_cast<unsigned char>(bytes[8 + static_cast<std::size_t>(i)]);
    header_at = 12;
  } else {
    throw ParseError(name, 0, "version",
                     "unsupported .npy format version " + std::to_string(major) + " (1-3 expected)");
  }
  if (header_at + header_len > bytes.size()) throw ParseError(name, 0, "header", "truncated .npy header");
  const std::string header = bytes.substr(header_at, header_len);
  const std::string descr = dict_value(header, "descr", name);
  if (descr != "'<f8'") {
    throw ParseError(name, 0, "descr", "dtype " + descr + " where little-endian float64 ('<f8') is expected");
  }
  const std::string order = dict_value(header, "fortran_order", name);
  if (order != "True" && order != "False") {
    throw ParseError(name, 0, "fortran_order", "value " + order + " where True or False is expected");
  }
  const bool fortran = order == "True";
  std::string shape = dict_value(header, "shape", name);
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')') {
    throw ParseError(name, 0, "shape", "value " + shape + " where a tuple is expected");
  }
  std::vector<std::size_t> dims;
  std::stringstream ss(shape.substr(1, shape.size() - 2));
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto f = item.find_first_not_of(' ');
    if (f == std::string::npos) continue;
    // Digits only: std::stoull would take "-1" as 2^64 - 1 and "3x" as 3.
    const std::string digits = item.substr(f, item.find_last_not_of(' ') - f + 1);
    unsigned long long d = 0;
    try {
      if (digits.find_first_not_of("0123456789") != std::string::npos) throw std::invalid_argument(digits);
      d = std::stoull(digits);
    } catch (const std::exception&) {
      throw ParseError(name, 0, "shape", "dimension '" + item + "' is not a non-negative integer");
    }
    dims.push_back(static_cast<std::size_t>(d));
  }
  if (dims.empty() || dims.size() > 2) {
    throw ParseError(name, 0, "shape",
                     "shape " + shape + " has " + std::to_string(dims.size()) + " dimensions; 1 or 2 are expected");
  }
  NpyArray a;
  a.rows = dims[0];
  a.cols = dims.size() == 2 ? dims[1] : 1;
  const std::size_t n = a.rows * a.cols;
  const std::size_t data_at = header_at + header_len;
  // (n * 8 must not wrap either: a huge shape would otherwise match a few bytes of data.)
  if ((a.cols != 0 && n / a.cols != a.rows) || n > std::numeric_limits<std::size_t>::max() / 8) {
    throw ParseError(name, 0, "shape", "shape " + shape + " overflows");
  }
  if (bytes.size() - data_at != n * 8) {
    throw ParseError(name, 0, "data",
                     "holds " + std::to_string(bytes.size() - data_at) + " bytes of data; shape " + shape +
                         " of float64 needs " + std::to_string(n * 8));
  }
  std::vector<double> raw(n);
  if (n > 0) std::memcpy(raw.data(), bytes.data() + data_at, n * 8);  // little-endian host (x86-64, ARM64)
  if (!fortran || a.cols == 1) {
    a.data = std::move(raw);
  } else {
    a.data.resize(n);
    for (std::size_t r = 0; r < a.rows; ++r) {
      for (std::size_t c = 0; c < a.cols; ++c) a.data[r * a.cols + c] = raw[c * a.rows + r];
    }
  }
  return a;
}

NpyArray read_npy(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("cannot open '" + file.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError("cannot read '" + file.string() + "'");
  return parse_npy(ss.str(), file.string());
}

}  // namespace nav4d::io::detail
