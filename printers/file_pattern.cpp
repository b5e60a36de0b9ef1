#include "printers/file_pattern.h"

#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

#include "common/enum_names.h"
#include "common/file_io.h"

namespace hogel {
namespace {

enum class Field { kCol, kRow, kIndex, kExt };

}  // namespace

template <>
struct EnumNames<Field> {
  static constexpr std::array<std::pair<Field, std::string_view>, 4> kNames{
      {{Field::kCol, "col"}, {Field::kRow, "row"}, {Field::kIndex, "index"}, {Field::kExt, "ext"}}};
};

namespace {

// Walks the pattern calling literal(text) and field(field, width); returns an error or "".
std::string Walk(const std::string& p, const std::function<void(const std::string&)>& literal,
                 const std::function<void(Field, int)>& field) {
  size_t i = 0;
  while (i < p.size()) {
    if (p[i] == '}') return "unmatched '}' at character " + std::to_string(i + 1);
    if (p[i] != '{') {
      literal(std::string(1, p[i]));
      ++i;
      continue;
    }
    size_t close = p.find('}', i);
    if (close == std::string::npos) return "unmatched '{' at character " + std::to_string(i + 1);
    std::string inner = p.substr(i + 1, close - i - 1);
    std::string name = inner;
    int width = 0;
    if (size_t colon = inner.find(':'); colon != std::string::npos) {
      name = inner.substr(0, colon);
      std::string spec = inner.substr(colon + 1);
      if (spec.size() < 2 || spec[0] != '0' || spec.size() > 3 ||
          spec.find_first_not_of("0123456789") != std::string::npos) {
        return "field '{" + inner.substr(0, 40) + "}' has a bad width; write e.g. {row:04}";
      }
      width = std::stoi(spec);
    }
    const std::optional<Field> f = FromName<Field>(name);
    if (!f) {
      return "unknown field '{" + name.substr(0, 40) +
             "}'; the fields are {col}, {row}, {index}, {ext}";
    }
    field(*f, width);
    i = close + 1;
  }
  return "";
}

}  // namespace

std::string ParsePattern(const std::string& pattern, PatternFields* fields) {
  *fields = {};
  if (pattern.empty()) return "is empty";
  if (pattern.front() == '/') return "must be a relative path";
  if (pattern.find("..") != std::string::npos) return "must not contain '..'";
  const std::string error = Walk(
      pattern, [](const std::string&) {},
      [&](Field f, int) {
        fields->has_col |= f == Field::kCol;
        fields->has_row |= f == Field::kRow;
        fields->has_index |= f == Field::kIndex;
      });
  if (!error.empty()) return error;
  // Fields expand to digits and the extension, never to '/': one expansion shows the components.
  if (!IsPlainRelativePath(ExpandPattern(pattern, 0, 0, 0, "ext"))) {
    return "is not a plain relative path (no empty, \".\" or \"..\" components, no leading or "
           "trailing '/', no control characters)";
  }
  return "";
}

std::string ExpandPattern(const std::string& pattern, int col, int row, long long index,
                          const std::string& ext) {
  std::string out;
  Walk(
      pattern, [&](const std::string& s) { out += s; },
      [&](Field f, int width) {
        if (f == Field::kExt) {
          out += ext;
          return;
        }
        const long long v = f == Field::kCol ? col : f == Field::kRow ? row : index;
        char buf[128];  // widths are at most 99 digits (ParsePattern)
        std::snprintf(buf, sizeof buf, "%0*lld", width, v);
        out += buf;
      });
  return out;
}

namespace {

int Digits(long long v) {
  int d = 1;
  while (v >= 10) {
    v /= 10;
    ++d;
  }
  return d;
}

struct Token {
  std::string literal;  // a literal character, or empty for a field
  Field field = Field::kExt;
  int width = 0;
};

std::vector<Token> Tokens(const std::string& pattern) {
  std::vector<Token> tokens;
  Walk(
      pattern,
      [&](const std::string& s) {
        tokens.push_back({s, Field::kExt, 0});
      },
      [&](Field f, int width) {
        tokens.push_back({"", f, width});
      });
  return tokens;
}

// True when every expansion can be read back left to right to the values of its fields: each
// field either has a fixed width over the grid (padded to at least its largest value's digits) or
// is followed by something that cannot be a digit. Then distinct hogels give distinct names as
// long as the fields that identify a hogel are present.
bool DecodesUniquely(const std::vector<Token>& tokens, long long max_col, long long max_row,
                     long long max_index, const std::string& ext) {
  for (size_t i = 0; i < tokens.size(); ++i) {
    const Token& t = tokens[i];
    if (!t.literal.empty() || t.field == Field::kExt) continue;
    const long long max = t.field == Field::kCol   ? max_col
                          : t.field == Field::kRow ? max_row
                                                   : max_index;
    if (t.width >= Digits(max)) continue;  // fixed width
    if (i + 1 == tokens.size()) continue;  // at the end
    const Token& next = tokens[i + 1];
    const char c = !next.literal.empty()                       ? next.literal[0]
                   : next.field == Field::kExt && !ext.empty() ? ext[0]
                                                               : '0';
    if (c < '0' || c > '9') continue;
    return false;
  }
  return true;
}

}  // namespace

std::string CheckPatternOnGrid(const std::string& pattern, const std::string& ext, int nx, int ny,
                               bool per_row, size_t max_name, size_t max_path) {
  PatternFields fields;
  if (std::string e = ParsePattern(pattern, &fields); !e.empty()) return e;
  const long long max_index = (long long)nx * ny - 1;
  // The longest names: padded fields grow with their values, so the largest values give them.
  const std::string longest = ExpandPattern(pattern, nx - 1, ny - 1, max_index, ext);
  size_t start = 0;
  while (start <= longest.size()) {
    size_t slash = longest.find('/', start);
    if (slash == std::string::npos) slash = longest.size();
    const size_t length = slash - start + (slash == longest.size() ? std::strlen(".partial") : 0);
    if (length > max_name) {
      return "gives names of " + std::to_string(length) + " characters (\"" +
             longest.substr(start, 40) +
             "...\" with its temporary suffix); this file system allows " +
             std::to_string(max_name);
    }
    start = slash + 1;
  }
  if (longest.size() + std::strlen(".partial") > max_path) {
    return "gives paths of " + std::to_string(longest.size()) +
           " characters below the output folder; this file system allows " +
           std::to_string(max_path);
  }
  const bool identifies = per_row ? fields.has_row || fields.has_index
                                  : (fields.has_col && fields.has_row) || fields.has_index;
  if (identifies &&
      DecodesUniquely(Tokens(pattern), per_row ? 0 : nx - 1, ny - 1, max_index, ext)) {
    return "";
  }
  const long long count = per_row ? ny : (long long)nx * ny;
  if (count > (4 << 20)) {
    return "cannot be shown to give every hogel its own file on a grid this large; pad the fields "
           "(e.g. {row:05}) or separate them with a non-digit";
  }
  std::unordered_map<std::string, std::pair<int, int>> seen;
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < (per_row ? 1 : nx); ++c) {
      std::string name = ExpandPattern(pattern, c, r, (long long)r * nx + c, ext);
      auto [it, fresh] = seen.emplace(std::move(name), std::pair<int, int>{c, r});
      if (!fresh) {
        const auto [c0, r0] = it->second;
        return per_row ? "gives rows " + std::to_string(r0) + " and " + std::to_string(r) +
                             " the same file \"" + it->first + "\""
                       : "gives hogels (col " + std::to_string(c0) + ", row " + std::to_string(r0) +
                             ") and (col " + std::to_string(c) + ", row " + std::to_string(r) +
                             ") the same file \"" + it->first +
                             "\"; pad the fields (e.g. {col:03}) " + "or separate them";
      }
    }
  }
  return "";
}

}  // namespace hogel
