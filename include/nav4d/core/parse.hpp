/// @file
/// @brief Checked number parsing for readers: full consumption, finite values only.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nav4d {

/// Parses a finite double; the whole (trimmed) text must be consumed. nullopt otherwise.
[[nodiscard]] std::optional<double> parse_double(std::string_view text);
/// Parses a base-10 integer; the whole (trimmed) text must be consumed. nullopt otherwise.
[[nodiscard]] std::optional<std::int64_t> parse_int64(std::string_view text);
/// Removes leading and trailing whitespace (space, tab, CR, LF).
[[nodiscard]] std::string_view trim(std::string_view text);
/// Splits on `sep`, keeping empty fields.
[[nodiscard]] std::vector<std::string_view> split(std::string_view text, char sep);
/// Splits on runs of whitespace, dropping empty fields.
[[nodiscard]] std::vector<std::string_view> split_whitespace(std::string_view text);
/// Exactly n comma-separated finite numbers ("0.1,-0.2,1.5"); throws InvalidArgument naming
/// `what`, the text and the expected form otherwise.
[[nodiscard]] std::vector<double> parse_number_list(std::string_view text, std::size_t n, std::string_view what);
/// Lower-case copy (ASCII).
[[nodiscard]] std::string to_lower(std::string_view text);

}  // namespace nav4d
