// Text that goes into other formats, escaped in one place: HTML, CSV (RFC 4180), and values echoed
// in messages (shortened, so a 1 MB value does not flood a terminal).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hogel {

// &, <, >, " and ' as entities: safe in element text and in quoted attribute values.
std::string HtmlEscape(std::string_view s);
// One CSV field: quoted (with doubled quotes) when it holds a comma, a quote, CR or LF.
std::string CsvField(std::string_view s);
// One CSV record: fields joined by commas, ended by "\n" (which every CSV reader accepts);
// quoting follows RFC 4180.
std::string CsvRow(const std::vector<std::string>& fields);
// A message from a library (OpenImageIO, Assimp, ...) as one line: line breaks become "; ", other
// control characters spaces, at most `max_chars` characters.
std::string OneLine(std::string_view s, size_t max_chars = 1000);
// At most `max_chars` of `s`, with "... (N bytes)" when cut; control characters shown as '?'.
std::string ShortValue(std::string_view s, size_t max_chars = 80);
// `s` with A-Z as a-z (file extensions, names compared without regard to case).
std::string AsciiLower(std::string s);
// v with `digits` decimals (printf %.*f).
std::string Fmt(double v, int digits);
// printf into a string (any length).
std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace hogel
