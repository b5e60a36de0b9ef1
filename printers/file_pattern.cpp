#include "printers/file_pattern.h"

#include <cstdio>
#include <functional>

namespace hogel {
namespace {

// Walks the pattern calling emit(literal) and field(name, width); returns an error or "".
std::string Walk(const std::string& p, const std::function<void(const std::string&)>& literal,
                 const std::function<bool(const std::string&, int)>& field) {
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
        return "field '{" + inner + "}' has a bad width; write e.g. {row:04}";
      }
      width = std::stoi(spec);
    }
    if (!field(name, width)) {
      return "unknown field '{" + name + "}'; the fields are {col}, {row}, {index}, {ext}";
    }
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
  return Walk(
      pattern, [](const std::string&) {},
      [&](const std::string& name, int) {
        if (name == "col") fields->has_col = true;
        else if (name == "row") fields->has_row = true;
        else if (name == "index") fields->has_index = true;
        else if (name != "ext") return false;
        return true;
      });
}

std::string ExpandPattern(const std::string& pattern, int col, int row, long long index,
                          const std::string& ext) {
  std::string out;
  Walk(
      pattern, [&](const std::string& s) { out += s; },
      [&](const std::string& name, int width) {
        if (name == "ext") {
          out += ext;
          return true;
        }
        long long v = name == "col" ? col : name == "row" ? row : index;
        char buf[32];
        std::snprintf(buf, sizeof buf, "%0*lld", width, v);
        out += buf;
        return true;
      });
  return out;
}

}  // namespace hogel
