// enum_names.hpp — an enum's text form from one table, both ways.
//
// Where an enum has a name per value (stored in a database column, written to JSON,
// read back from a file), one table of {value, name} pairs holds them and both
// directions read it, so a new value is added in one place:
//
//   constexpr EnumNames<Colour, 2> kColour{{{Colour::red, "red"}, {Colour::blue, "blue"}}};
//   name_of(kColour, Colour::red, "?")   -> "red"
//   value_named(kColour, "blue")         -> Colour::blue
//   value_named(kColour, "Blue")         -> nullopt (names match exactly, case and all)
//
// Both are linear scans (tables here hold a handful of entries); nothing allocates or throws.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace ats::input {

/// The {value, name} pairs of an enum, in the order the caller wants them listed.
template <class E, std::size_t N>
using EnumNames = std::array<std::pair<E, std::string_view>, N>;

/// The name `table` gives `value`; `fallback` when the table does not list it
/// (e.g. a value cast from an out-of-range integer).
template <class E, std::size_t N>
constexpr std::string_view name_of(const EnumNames<E, N>& table, E value, std::string_view fallback) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return fallback;
}

/// The value `table` names `name` (exact, case-sensitive match); nullopt when none is.
template <class E, std::size_t N>
constexpr std::optional<E> value_named(const EnumNames<E, N>& table, std::string_view name) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  return std::nullopt;
}

}  // namespace ats::input
