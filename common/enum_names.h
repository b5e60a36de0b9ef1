// Closed sets — methods, filters, kernels, layouts, formats, compressions, ... — are enums. Each
// enum states its names once, in a specialisation of EnumNames next to its definition; they are
// parsed once, where a file is read (ConfigTable::Enum), and written back from the same table.
//
//   enum class Layout { kPerHogel, kPerRow };
//   template <> struct EnumNames<Layout> {
//     static constexpr std::array<std::pair<Layout, std::string_view>, 2> kNames{
//         {{Layout::kPerHogel, "per_hogel"}, {Layout::kPerRow, "per_row"}}};
//   };
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hogel {

template <typename E>
struct EnumNames;  // specialised per enum: static constexpr std::array<std::pair<E,
                   // std::string_view>, N> kNames

// The name of a value, as files spell it.
template <typename E>
constexpr std::string_view Name(E value) {
  for (const auto& [e, name] : EnumNames<E>::kNames) {
    if (e == value) return name;
  }
  return "?";
}

// The same as a std::string, for messages and files.
template <typename E>
std::string NameOf(E value) {
  return std::string(Name(value));
}

// The value a name spells; nullopt for a name that is not in the set.
template <typename E>
constexpr std::optional<E> FromName(std::string_view name) {
  for (const auto& [e, n] : EnumNames<E>::kNames) {
    if (n == name) return e;
  }
  return std::nullopt;
}

// Every name, in the table's order (for messages that list the valid ones).
template <typename E>
std::vector<std::string> AllNames() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<E>::kNames) out.emplace_back(entry.second);
  return out;
}

}  // namespace hogel
