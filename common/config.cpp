#include "common/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "common/file_io.h"
#include "common/text.h"

namespace hogel {

// All tables reached from one parsed root share this: the root document (kept alive), and for each
// table that was handed out, the keys read from it.
struct ConfigTable::Shared {
  std::string file;
  Diagnostics* diags = nullptr;
  toml::table root;
  struct Entry {
    const toml::table* table;
    std::string prefix;
    std::set<std::string, std::less<>> used;
    std::set<std::string, std::less<>> known;  // every key asked for, present or not
  };
  std::vector<Entry> entries;
};

namespace {

std::string DescribeInFull(const toml::node& node);
std::string Unshield(std::string_view text);

std::string Describe(const toml::node& node) {
  return ShortValue(DescribeInFull(node));
}

std::string DescribeInFull(const toml::node& node) {
  // Printed here rather than by toml++'s formatter, which has undefined behaviour on arrays of
  // small floats (see common/CMakeLists.txt).
  std::ostringstream out;
  if (node.is_string()) {
    out << '"' << Unshield(node.as_string()->get()) << '"';
  } else if (const toml::array* a = node.as_array()) {
    out << "[";
    for (size_t i = 0; i < a->size(); ++i) out << (i ? ", " : "") << DescribeInFull(*a->get(i));
    out << "]";
  } else if (node.is_table()) {
    out << "a table";
  } else {
    node.visit([&](auto&& v) {
      if constexpr (toml::is_value<decltype(v)>) out << v.get();
    });
  }
  return out.str();
}

const char* TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date/time";
  }
}

std::string FormatNumber(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::optional<double> AsNumber(const toml::node& node) {
  if (auto i = node.value_exact<int64_t>()) return static_cast<double>(*i);
  if (auto f = node.value_exact<double>()) return *f;
  return std::nullopt;
}

// toml++ parses nested arrays, inline tables and dotted keys recursively: a key of 100 000 parts
// or brackets nested 100 000 deep overflow the stack. Such text is refused before it is parsed,
// by a scan that follows TOML's strings and comments: no key longer than kMaxKeyParts parts, no
// nesting deeper than kMaxNesting. The scan also refuses non-ASCII characters where TOML allows
// none (outside strings and comments) and where toml++ 3.3 tests them for whitespace (right
// after a backslash in a multi-line string, and where a line-ending backslash resumes): its
// whitespace test reaches __builtin_unreachable for most non-ASCII code points.
constexpr int kMaxKeyParts = 32;
constexpr int kMaxNesting = 32;

std::string CheckStructure(const std::string& text) {
  std::vector<char> open;  // '[' or '{' of the values being read
  bool in_key = true;      // reading a key: at a line start (outside values), after '{' or ','
  bool header = false;     // inside a [table] or [[array]] header
  int parts = 1, line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      --i;
      continue;
    }
    if (c == '"' || c == '\'') {
      const bool triple = text.compare(i, 3, std::string(3, c)) == 0;
      const std::string close = triple ? std::string(3, c) : std::string(1, c);
      size_t j = i + close.size();
      while (j < text.size() && text.compare(j, close.size(), close) != 0) {
        if (c == '"' && text[j] == '\\' && j + 1 < text.size()) {  // escapes only in basic strings
          ++j;
          if (triple && static_cast<unsigned char>(text[j]) >= 0x80) {
            return "line " + std::to_string(line) +
                   " has a non-ASCII character right after a backslash";
          }
          if (triple && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r' || text[j] == '\n')) {
            // A line-ending backslash: the whitespace after it is skipped, then text resumes.
            size_t k = j;
            while (k < text.size() &&
                   (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n'))
              ++k;
            if (k < text.size() && static_cast<unsigned char>(text[k]) >= 0x80) {
              return "line " + std::to_string(line) +
                     " has a non-ASCII character right after a line-ending backslash";
            }
          }
        }
        if (text[j] == '\n') ++line;
        ++j;
      }
      i = j + close.size() - 1;
      continue;
    }
    if (static_cast<unsigned char>(c) >= 0x80) {
      return "line " + std::to_string(line) +
             " has a non-ASCII character outside a string or comment (TOML allows none there)";
    }
    if (c == '\n') {
      ++line;
      if (open.empty()) {
        in_key = true;
        header = false;
        parts = 1;
      }
      continue;
    }
    if ((in_key || header) && c == '.') {
      if (++parts > kMaxKeyParts) {
        return "line " + std::to_string(line) + " has a key of more than " +
               std::to_string(kMaxKeyParts) + " dotted parts";
      }
      continue;
    }
    if (in_key && open.empty() && c == '[') {
      header = true;
      in_key = false;
      continue;
    }
    if (header) continue;
    if (in_key && c == '=') {
      in_key = false;
      parts = 1;
      continue;
    }
    if (in_key) continue;
    if (c == '[' || c == '{') {
      open.push_back(c);
      if (int(open.size()) > kMaxNesting) {
        return "line " + std::to_string(line) + " nests arrays or inline tables more than " +
               std::to_string(kMaxNesting) + " deep";
      }
      if (c == '{') in_key = true;
    } else if ((c == ']' || c == '}') && !open.empty()) {
      open.pop_back();
    } else if (c == ',' && !open.empty() && open.back() == '{') {
      in_key = true;
      parts = 1;
    }
  }
  return "";
}

// toml++ 3.3's test for non-ASCII whitespace (unicode_autogenerated.h) reaches
// __builtin_unreachable for U+00A1..U+0499, U+2C8E..U+3087 and U+FB06..U+FEFE (but U+3000), and
// its parser applies it wherever it looks for the end of a token, including inside invalid text
// no scan can predict. So toml++ never sees those code points: they are moved to plane 15's
// private-use area (U+F00A1 and so on), which the test rejects at once, and moved back in every
// string and key read from the parsed document. Text that already uses plane 15 is refused.
constexpr uint32_t kShieldBase = 0xF0000;

bool Unsafe(uint32_t cp) {
  return (cp >= 0xA1 && cp <= 0x499) || (cp >= 0x2C8E && cp <= 0x3087 && cp != 0x3000) ||
         (cp >= 0xFB06 && cp <= 0xFEFE);
}

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    *out += char(cp);
  } else if (cp < 0x800) {
    *out += char(0xC0 | (cp >> 6));
    *out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    *out += char(0xE0 | (cp >> 12));
    *out += char(0x80 | ((cp >> 6) & 0x3F));
    *out += char(0x80 | (cp & 0x3F));
  } else {
    *out += char(0xF0 | (cp >> 18));
    *out += char(0x80 | ((cp >> 12) & 0x3F));
    *out += char(0x80 | ((cp >> 6) & 0x3F));
    *out += char(0x80 | (cp & 0x3F));
  }
}

// Decodes the UTF-8 sequence at text[i] (well-formed or not: `length` 1 for a stray byte).
uint32_t DecodeUtf8(std::string_view text, size_t i, size_t* length) {
  const unsigned char c = static_cast<unsigned char>(text[i]);
  const size_t n = c < 0x80           ? 1
                   : (c >> 5) == 0x6  ? 2
                   : (c >> 4) == 0xE  ? 3
                   : (c >> 3) == 0x1E ? 4
                                      : 0;
  if (n == 0 || i + n > text.size()) {
    *length = 1;
    return 0xFFFFFFFF;
  }
  uint32_t cp = n == 1 ? c : c & (0x7F >> n);
  for (size_t k = 1; k < n; ++k) {
    const unsigned char cc = static_cast<unsigned char>(text[i + k]);
    if ((cc >> 6) != 0x2) {
      *length = 1;
      return 0xFFFFFFFF;
    }
    cp = (cp << 6) | (cc & 0x3F);
  }
  *length = n;
  return cp;
}

// `shield`: unsafe code points to plane 15; otherwise back. Returns false when shielding meets
// plane 15 already in the text.
bool MapCodePoints(std::string_view text, bool shield, std::string* out) {
  out->clear();
  out->reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    size_t n = 1;
    const uint32_t cp = DecodeUtf8(text, i, &n);
    const bool plane15 = cp >= kShieldBase && cp <= kShieldBase + 0xFFFF;
    if (shield && plane15) return false;
    if (shield && cp != 0xFFFFFFFF && Unsafe(cp)) {
      AppendUtf8(kShieldBase + cp, out);
    } else if (!shield && plane15) {
      AppendUtf8(cp - kShieldBase, out);
    } else {
      out->append(text.substr(i, n));
    }
    i += n;
  }
  return true;
}

std::string Unshield(std::string_view text) {
  std::string out;
  MapCodePoints(text, false, &out);
  return out;
}

// Levenshtein distance, for "did you mean".
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The known key closest to `key`, when it is close enough to be a slip (a third of its length).
std::string ClosestKey(const std::string& key, const std::set<std::string, std::less<>>& known) {
  std::string best;
  size_t best_distance = std::max<size_t>(1, key.size() / 3) + 1;
  for (const std::string& k : known) {
    const size_t d = EditDistance(key, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

}  // namespace

ConfigTable::ConfigTable(std::shared_ptr<Shared> shared, size_t entry)
    : shared_(std::move(shared)), entry_(entry) {}

std::optional<ConfigTable> ConfigTable::ParseText(const std::string& text, const std::string& file,
                                                  Diagnostics* diags) {
  if (std::string problem = CheckStructure(text); !problem.empty()) {
    diags->Add(file, 0, 0, "not a job or profile hogel reads: " + problem);
    return std::nullopt;
  }
  std::string shielded;
  if (!MapCodePoints(text, true, &shielded)) {
    diags->Add(file, 0, 0,
               "uses characters of Unicode plane 15 (private use U+F0000..U+FFFFF), "
               "which hogel reserves");
    return std::nullopt;
  }
  auto shared = std::make_shared<Shared>();
  shared->file = file;
  shared->diags = diags;
  try {
    shared->root = toml::parse(shielded, file);
  } catch (const toml::parse_error& e) {
    diags->Add(file, static_cast<int>(e.source().begin.line),
               static_cast<int>(e.source().begin.column),
               "not valid TOML: " + Unshield(e.description()));
    return std::nullopt;
  }
  shared->entries.push_back({&shared->root, "", {}});
  return ConfigTable(std::move(shared), 0);
}

std::optional<ConfigTable> ConfigTable::ParseFile(const std::string& path, Diagnostics* diags) {
  std::string text;
  try {
    text = ReadInputFile(path, kMaxConfigBytes, "TOML file");
  } catch (const InputError& e) {
    for (const Diagnostic& d : e.Items()) diags->Add(d.file, d.line, d.column, d.message);
    return std::nullopt;
  }
  return ParseText(text, path, diags);
}

const std::string& ConfigTable::File() const {
  return shared_->file;
}

std::string ConfigTable::KeyName(std::string_view key) const {
  const std::string& prefix = shared_->entries[entry_].prefix;
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

bool ConfigTable::Has(std::string_view key) const {
  shared_->entries[entry_].known.emplace(key);
  return shared_->entries[entry_].table->contains(key);
}

bool ConfigTable::IsTable(std::string_view key) const {
  const toml::node* node = shared_->entries[entry_].table->get(key);
  return node && node->is_table();
}

bool ConfigTable::IsString(std::string_view key) const {
  const toml::node* node = shared_->entries[entry_].table->get(key);
  return node && node->is_string();
}

const toml::node* ConfigTable::Get(std::string_view key) {
  auto& entry = shared_->entries[entry_];
  entry.known.emplace(key);
  const toml::node* node = entry.table->get(key);
  if (node) entry.used.emplace(key);
  return node;
}

void ConfigTable::TypeError(std::string_view key, const toml::node& node, const char* expected) {
  const auto& src = node.source();
  shared_->diags->Add(shared_->file, static_cast<int>(src.begin.line),
                      static_cast<int>(src.begin.column),
                      "'" + KeyName(key) + "' is " + TypeName(node) + " (" + Describe(node) +
                          "); expected " + expected);
}

void ConfigTable::Error(std::string_view key, const std::string& message) {
  // Walk a dotted path down from this table to find the node's location.
  // Missing keys are located at the deepest table of the path that exists.
  const toml::node* node = shared_->entries[entry_].table;
  std::string_view rest = key;
  while (!rest.empty()) {
    size_t dot = rest.find('.');
    std::string_view part = rest.substr(0, dot);
    const toml::node* next = node->is_table() ? node->as_table()->get(part) : nullptr;
    if (!next) break;
    node = next;
    rest = dot == std::string_view::npos ? std::string_view{} : rest.substr(dot + 1);
  }
  const auto& src = node->source();
  shared_->diags->Add(shared_->file, static_cast<int>(src.begin.line),
                      static_cast<int>(src.begin.column), "'" + KeyName(key) + "' " + message);
}

template <typename T, typename Read, typename InRange>
T ConfigTable::Ranged(std::string_view key, T fallback, const char* kind, const Read& read,
                      const InRange& in_range, const std::string& range) {
  const toml::node* node = Get(key);
  if (!node) return fallback;
  std::optional<T> v = read(*node);
  if (!v) {
    TypeError(key, *node, kind);
    return fallback;
  }
  if (!in_range(*v)) {
    Error(key, "is " + Describe(*node) + "; expected " + kind + " in " + range);
    return fallback;
  }
  return *v;
}

double ConfigTable::Number(std::string_view key, double fallback, double min, double max) {
  return Ranged<double>(
      key, fallback, "a number", AsNumber,
      [&](double v) { return std::isfinite(v) && v >= min && v <= max; },
      "[" + FormatNumber(min) + ", " + FormatNumber(max) + "]");
}

double ConfigTable::NumberOpen(std::string_view key, double fallback, double min, double max) {
  return Ranged<double>(
      key, fallback, "a number", AsNumber,
      [&](double v) { return std::isfinite(v) && v > min && v < max; },
      "(" + FormatNumber(min) + ", " + FormatNumber(max) + "), bounds excluded");
}

int64_t ConfigTable::Integer(std::string_view key, int64_t fallback, int64_t min, int64_t max) {
  return Ranged<int64_t>(
      key, fallback, "an integer", [](const toml::node& n) { return n.value_exact<int64_t>(); },
      [&](int64_t v) { return v >= min && v <= max; },
      "[" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

bool ConfigTable::Bool(std::string_view key, bool fallback) {
  const toml::node* node = Get(key);
  if (!node) return fallback;
  std::optional<bool> v = node->value_exact<bool>();
  if (!v) {
    TypeError(key, *node, "true or false");
    return fallback;
  }
  return *v;
}

std::string ConfigTable::String(std::string_view key, std::string fallback,
                                const std::vector<std::string>& allowed) {
  const toml::node* node = Get(key);
  if (!node) return fallback;
  std::optional<std::string> v = node->value_exact<std::string>();
  if (v) *v = Unshield(*v);
  std::string choices;
  for (const std::string& a : allowed) choices += (choices.empty() ? "\"" : ", \"") + a + "\"";
  if (!v) {
    std::string expected = allowed.empty() ? "a string" : "one of " + choices;
    TypeError(key, *node, expected.c_str());
    return fallback;
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *v) == allowed.end()) {
    Error(key, "is \"" + ShortValue(*v) + "\"; expected one of " + choices);
    return fallback;
  }
  return *v;
}

std::vector<double> ConfigTable::Numbers(std::string_view key, std::vector<double> fallback,
                                         size_t count, double min, double max) {
  const toml::node* node = Get(key);
  if (!node) return fallback;
  const toml::array* array = node->as_array();
  std::string expected = "an array of " + std::to_string(count) + " numbers in [" +
                         FormatNumber(min) + ", " + FormatNumber(max) + "]";
  if (!array || array->size() != count) {
    Error(key, "is " + Describe(*node) + "; expected " + expected);
    return fallback;
  }
  std::vector<double> out;
  for (const toml::node& item : *array) {
    std::optional<double> v = AsNumber(item);
    if (!v || !std::isfinite(*v) || *v < min || *v > max) {
      Error(key, "is " + Describe(*node) + "; expected " + expected);
      return fallback;
    }
    out.push_back(*v);
  }
  return out;
}

std::vector<int64_t> ConfigTable::Integers(std::string_view key, std::vector<int64_t> fallback,
                                           size_t count, int64_t min, int64_t max) {
  const toml::node* node = Get(key);
  if (!node) return fallback;
  const toml::array* array = node->as_array();
  std::string expected = "an array of " + std::to_string(count) + " integers in [" +
                         std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!array || array->size() != count) {
    Error(key, "is " + Describe(*node) + "; expected " + expected);
    return fallback;
  }
  std::vector<int64_t> out;
  for (const toml::node& item : *array) {
    std::optional<int64_t> v = item.value_exact<int64_t>();
    if (!v || *v < min || *v > max) {
      Error(key, "is " + Describe(*node) + "; expected " + expected);
      return fallback;
    }
    out.push_back(*v);
  }
  return out;
}

std::optional<ConfigTable> ConfigTable::Table(std::string_view key) {
  const toml::node* node = Get(key);
  if (!node) return std::nullopt;
  if (!node->is_table()) {
    TypeError(key, *node, "a table");
    return std::nullopt;
  }
  shared_->entries.push_back({node->as_table(), KeyName(key), {}});
  return ConfigTable(shared_, shared_->entries.size() - 1);
}

std::vector<ConfigTable> ConfigTable::Tables(std::string_view key) {
  std::vector<ConfigTable> out;
  const toml::node* node = Get(key);
  if (!node) return out;
  const toml::array* array = node->as_array();
  if (!array || !array->is_array_of_tables()) {
    TypeError(key, *node, "an array of tables ([[...]])");
    return out;
  }
  for (size_t i = 0; i < array->size(); ++i) {
    std::string prefix = KeyName(key) + "[" + std::to_string(i) + "]";
    shared_->entries.push_back({(*array)[i].as_table(), prefix, {}});
    out.push_back(ConfigTable(shared_, shared_->entries.size() - 1));
  }
  return out;
}

void ConfigTable::RefuseUnread(const std::string& message) {
  Shared::Entry& entry = shared_->entries[entry_];
  std::vector<std::string> unread;
  for (auto&& [k, v] : *entry.table) {
    // A near miss of a key the table does read is left to ReportUnused's "did you mean".
    if (!entry.used.count(k.str()) && ClosestKey(std::string(k.str()), entry.known).empty())
      unread.emplace_back(k.str());
  }
  for (const std::string& k : unread) {
    Error(k, message);
    entry.used.insert(k);
  }
}

void ConfigTable::ReportUnused() {
  for (const Shared::Entry& entry : shared_->entries) {
    for (auto&& [k, v] : *entry.table) {
      if (entry.used.count(k.str())) continue;
      const std::string key = Unshield(k.str());
      std::string name = entry.prefix.empty() ? key : entry.prefix + "." + key;
      const std::string guess = ClosestKey(std::string(k.str()), entry.known);
      shared_->diags->Add(shared_->file, static_cast<int>(k.source().begin.line),
                          static_cast<int>(k.source().begin.column),
                          "unknown key '" + ShortValue(name) + "'" +
                              (guess.empty() ? " (misspelt, or not valid here)"
                                             : "; did you mean '" + guess + "'?"));
    }
  }
}

}  // namespace hogel
