#include "formats/lightfield.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/file_io.h"
#include "common/geodesic.h"
#include "common/hash.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

constexpr char kDirsMagic[8] = {'H', 'G', 'L', 'D', 'I', 'R', 'S', '\0'};
constexpr char kSampMagic[8] = {'H', 'G', 'L', 'S', 'A', 'M', 'P', '\0'};
constexpr size_t kDirRecord = 8 + 3 * 4 + 8;

// Little-endian byte building (x86 and ARM are little-endian; static_assert guards the rest).
static_assert(std::endian::native == std::endian::little, "light-field files are little-endian");

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

class Reader {
 public:
  Reader(const std::string& path, std::string bytes) : path_(path), bytes_(std::move(bytes)) {}
  template <typename T>
  T Get(const char* what) {
    if (pos_ + sizeof(T) > bytes_.size()) Fail(std::string("truncated: ends inside ") + what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  size_t Left() const { return bytes_.size() - pos_; }
  size_t Pos() const { return pos_; }
  const std::string& Bytes() const { return bytes_; }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_, what); }

 private:
  std::string path_;
  std::string bytes_;
  size_t pos_ = 0;
};

// The largest light-field file: a frequency-512 table (5.2 M records of 32 bytes).
constexpr int64_t kMaxFileBytes = (int64_t(20) << 18) * 32 + 4096;

// Checks the magic and returns the version, which must be one of `versions` ("1" or "1 and 2").
uint32_t CheckMagic(Reader& r, const char (&magic)[8], const char* kind, uint32_t newest) {
  if (r.Left() < 8 || std::memcmp(r.Bytes().data(), magic, 8) != 0) {
    r.Fail(std::string("not a hogel ") + kind + " file (bad magic)");
  }
  r.Get<uint64_t>("the magic");
  uint32_t version = r.Get<uint32_t>("the version");
  if (version < 1 || version > newest) {
    r.Fail("version " + std::to_string(version) + " is not supported (this build reads versions 1.." +
           std::to_string(newest) + ")");
  }
  return version;
}

// The payload must be exactly `payload` bytes followed by the checksum of everything before it.
void CheckRest(Reader& r, uint64_t payload) {
  if (r.Left() != payload + 8) {
    r.Fail("size mismatch: the header announces " + std::to_string(payload) +
           " payload bytes, the file has " +
           (r.Left() >= 8 ? std::to_string(r.Left() - 8) : std::string("fewer")) +
           " (truncated or trailing bytes)");
  }
  uint64_t expected = Hash64(r.Bytes().data(), r.Bytes().size() - 8);
  uint64_t stored;
  std::memcpy(&stored, r.Bytes().data() + r.Bytes().size() - 8, 8);
  if (stored != expected) r.Fail("corrupt: checksum mismatch");
}

uint64_t Finish(std::string* bytes) {
  uint64_t sum = Hash64(bytes->data(), bytes->size());
  Put(bytes, sum);
  return sum;
}

}  // namespace

std::string EncodeDirectionTable(const DirectionTable& t, uint64_t* checksum) {
  std::string out(kDirsMagic, 8);
  const int level = DppLevelOf(t.frequency);
  Put(&out, level >= 0 ? kLevelTableVersion : kFrequencyTableVersion);
  Put(&out, uint32_t(level >= 0 ? level : t.frequency));
  Put(&out, uint64_t(t.triangles.size()));
  for (size_t i = 0; i < t.triangles.size(); ++i) {
    Put(&out, uint64_t(t.triangles[i]));
    for (int k = 0; k < 3; ++k) Put(&out, t.xyz[i * 3 + k]);
    Put(&out, t.solid_angles[i]);
  }
  const uint64_t sum = Finish(&out);
  if (checksum) *checksum = sum;
  return out;
}

std::string EncodeHogelSamples(const HogelSamples& s) {
  std::string out(kSampMagic, 8);
  Put(&out, kSampleFileVersion);
  Put(&out, uint32_t(3));
  Put(&out, int32_t(s.col));
  Put(&out, int32_t(s.row));
  Put(&out, uint64_t(s.rgb.size() / 3));
  Put(&out, s.table_checksum);
  out.append(reinterpret_cast<const char*>(s.rgb.data()), s.rgb.size() * sizeof(float));
  Finish(&out);
  return out;
}

DirectionTable DecodeDirectionTable(std::string bytes, const std::string& path, uint64_t* checksum) {
  Reader r(path, std::move(bytes));
  const uint32_t version = CheckMagic(r, kDirsMagic, "direction-table", kFrequencyTableVersion);
  DirectionTable t;
  const uint32_t resolution = r.Get<uint32_t>(version == kLevelTableVersion ? "the level" : "the frequency");
  uint64_t count = r.Get<uint64_t>("the count");
  if (version == kLevelTableVersion) {
    if (resolution > uint32_t(kMaxDppLevel)) {
      r.Fail("level " + std::to_string(resolution) + " is out of range 0.." +
             std::to_string(kMaxDppLevel));
    }
    t.frequency = 1 << resolution;
  } else {
    if (resolution < 1 || resolution > uint32_t(kMaxDppFrequency)) {
      r.Fail("frequency " + std::to_string(resolution) + " is out of range 1.." +
             std::to_string(kMaxDppFrequency));
    }
    t.frequency = int(resolution);
    if (DppLevelOf(t.frequency) >= 0) {
      r.Fail("frequency " + std::to_string(resolution) + " is a power of two, which version 1 says as level " +
             std::to_string(DppLevelOf(t.frequency)) + " (version 2 is only for the others)");
    }
  }
  if (count > uint64_t(DppTriangleCount(t.frequency))) {
    r.Fail("count exceeds the frequency's triangles");
  }
  CheckRest(r, count * kDirRecord);
  for (uint64_t i = 0; i < count; ++i) {
    t.triangles.push_back(int64_t(r.Get<uint64_t>("a record")));
    for (int k = 0; k < 3; ++k) t.xyz.push_back(r.Get<float>("a record"));
    t.solid_angles.push_back(r.Get<double>("a record"));
  }
  if (checksum) std::memcpy(checksum, r.Bytes().data() + r.Bytes().size() - 8, 8);
  return t;
}

HogelSamples DecodeHogelSamples(std::string bytes, const std::string& path) {
  Reader r(path, std::move(bytes));
  CheckMagic(r, kSampMagic, "light-field sample", kSampleFileVersion);
  HogelSamples s;
  uint32_t channels = r.Get<uint32_t>("the channel count");
  if (channels != 3) r.Fail("has " + std::to_string(channels) + " channels; expected 3");
  s.col = r.Get<int32_t>("the column");
  s.row = r.Get<int32_t>("the row");
  uint64_t count = r.Get<uint64_t>("the count");
  s.table_checksum = r.Get<uint64_t>("the table checksum");
  if (count > (uint64_t(20) << 18)) r.Fail("count " + std::to_string(count) + " is impossible");
  CheckRest(r, count * 3 * sizeof(float));
  s.rgb.resize(count * 3);
  std::memcpy(s.rgb.data(), r.Bytes().data() + r.Pos(), s.rgb.size() * sizeof(float));
  return s;
}

uint64_t WriteDirectionTable(const std::string& path, const DirectionTable& table) {
  uint64_t sum = 0;
  WriteFileAtomically(path, EncodeDirectionTable(table, &sum));
  return sum;
}

void WriteHogelSamples(const std::string& path, const HogelSamples& samples) {
  WriteFileAtomically(path, EncodeHogelSamples(samples));
}

DirectionTable ReadDirectionTable(const std::string& path, uint64_t* checksum) {
  return DecodeDirectionTable(ReadInputFile(path, kMaxFileBytes, "direction table"), path, checksum);
}

HogelSamples ReadHogelSamples(const std::string& path) {
  return DecodeHogelSamples(ReadInputFile(path, kMaxFileBytes, "light-field sample file"), path);
}

}  // namespace hogel
