#include "scene/mesh_precheck.h"

#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/error.h"
#include "common/file_io.h"
#include "common/text.h"

namespace hogel {
namespace {

constexpr size_t kHeaderBytes = 1 << 20;  // no real header is longer

// Bytes of a binary PLY scalar type; 0 for an unknown one.
int PlyTypeBytes(const std::string& type) {
  static const std::pair<const char*, int> kTypes[] = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, bytes] : kTypes)
    if (type == name) return bytes;
  return 0;
}

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  uint64_t min_bytes = 0;  // binary: bytes of one element at the least
  uint64_t values = 0;     // ascii: numbers in one element at the least
};

void CheckPly(const std::string& path, const std::string& head, int64_t file_bytes) {
  std::istringstream in(head);
  std::string line, format;
  std::vector<PlyElement> elements;
  size_t header_end = std::string::npos;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "end_header") {
      header_end = size_t(in.tellg() == std::streampos(-1) ? head.size() : size_t(in.tellg()));
      break;
    }
    if (word == "format") {
      words >> format;
    } else if (word == "element") {
      PlyElement e;
      std::string count;
      words >> e.name >> count;
      if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos ||
          count.size() > 19) {
        throw InputError(path + ":" + std::to_string(number),
                         "PLY element '" + ShortValue(e.name) + "' has count \"" +
                             ShortValue(count) + "\"; expected a whole number");
      }
      e.count = std::stoull(count);
      elements.push_back(e);
    } else if (word == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type;
        words >> count_type;
        elements.back().min_bytes += uint64_t(PlyTypeBytes(count_type));
      } else {
        elements.back().min_bytes += uint64_t(PlyTypeBytes(type));
      }
      elements.back().values += 1;
    }
  }
  if (header_end == std::string::npos) {
    throw InputError(path, "PLY header has no end_header line in its first " +
                               std::to_string(kHeaderBytes >> 10) +
                               " KiB (truncated or not a PLY file)");
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian" && format != "binary_big_endian") {
    throw InputError(path, "PLY format \"" + ShortValue(format) +
                               "\" is not ascii, binary_little_endian or binary_big_endian");
  }
  // Every element needs bytes: binary its properties' sizes, ASCII at least a digit and a separator
  // per number. A count the file cannot hold is refused before anything is allocated for it.
  const uint64_t body = uint64_t(file_bytes) - std::min<uint64_t>(header_end, uint64_t(file_bytes));
  long double needed = 0;
  bool faces = false;
  for (const PlyElement& e : elements) {
    const uint64_t per = ascii ? 2 * e.values : e.min_bytes;
    needed += (long double)e.count * (long double)per;
    if (e.name == "face" && e.count > 0) faces = true;
    if (needed > (long double)body + 1) {
      throw InputError(path, "PLY header declares " + std::to_string(e.count) + " " +
                                 ShortValue(e.name) + " elements, which need at least " +
                                 std::to_string((unsigned long long)needed) +
                                 " bytes; the file holds " + std::to_string(body) +
                                 " after its header (corrupt or truncated)");
    }
  }
  if (!faces) {
    throw InputError(path,
                     "the PLY file has no faces (a point cloud?); hogel renders triangle "
                     "meshes");
  }
}

void CheckOff(const std::string& path, const std::string& head, int64_t file_bytes) {
  std::istringstream in(head);
  std::string first;
  in >> first;
  // "OFF", "COFF", "NOFF", "STOFF", ... optionally followed by the counts on the same line.
  if (first.size() < 3 || first.compare(first.size() - 3, 3, "OFF") != 0) return;  // Assimp decides
  std::string token;
  std::vector<uint64_t> counts;
  while (counts.size() < 2 && in >> token) {
    if (token[0] == '#') {
      std::getline(in, token);
      continue;
    }
    if (token.find_first_not_of("0123456789") != std::string::npos || token.size() > 19) {
      throw InputError(path,
                       "OFF header count \"" + ShortValue(token) + "\" is not a whole number");
    }
    counts.push_back(std::stoull(token));
  }
  if (counts.size() < 2) throw InputError(path, "OFF header has no vertex and face counts");
  // ASCII: a vertex is at least "0 0 0\n" (6 bytes), a face at least "3 0 1 2\n" (8 bytes).
  const long double needed = (long double)counts[0] * 6 + (long double)counts[1] * 8;
  if (needed > (long double)file_bytes) {
    throw InputError(path, "OFF header declares " + std::to_string(counts[0]) + " vertices and " +
                               std::to_string(counts[1]) + " faces, which need at least " +
                               std::to_string((unsigned long long)needed) +
                               " bytes; the file has " + std::to_string(file_bytes) +
                               " (corrupt or truncated)");
  }
}

}  // namespace

void PrecheckMeshFile(const std::string& path) {
  const int64_t bytes = CheckInputFile(path, kMaxMeshFileBytes, "mesh file");
  std::ifstream in(path, std::ios::binary);
  std::string head(size_t(std::min<int64_t>(bytes, int64_t(kHeaderBytes))), '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  const std::string ext = AsciiLower(path.substr(
      path.find_last_of('.') == std::string::npos ? path.size() : path.find_last_of('.')));
  if (head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0) {
    CheckPly(path, head, bytes);
  } else if (ext == ".off") {
    CheckOff(path, head, bytes);
  }
}

}  // namespace hogel
