/// @file
/// @brief One spelling table per enum that reaches a file or the command line: the enum's values
/// with their names, beside the enum's declaration. Files, summaries and the CLI (bound directly
/// into CLI11) all use the table, so a value has one spelling everywhere.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace nav4d {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

/// The name of a value (the first entry with it); "?" if the table lacks it.
template <class E, std::size_t N>
[[nodiscard]] constexpr std::string_view name_of(const EnumNames<E, N>& table, E value) {
  for (const auto& e : table) {
    if (e.value == value) return e.name;
  }
  return "?";
}

/// The value a name spells, if any (exact match).
template <class E, std::size_t N>
[[nodiscard]] constexpr std::optional<E> value_of(const EnumNames<E, N>& table, std::string_view name) {
  for (const auto& e : table) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

/// "a, b or c": the names, for messages.
template <class E, std::size_t N>
[[nodiscard]] std::string names_list(const EnumNames<E, N>& table) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += table[i].name;
  }
  return out;
}

}  // namespace nav4d
