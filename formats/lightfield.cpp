#include "formats/lightfield.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/binary.h"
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

// The largest light-field file: a frequency-512 table (5.2 M records of 32 bytes).
constexpr int64_t kMaxFileBytes = (int64_t(20) << 18) * 32 + 4096;

}  // namespace

std::string EncodeDirectionTable(const DirectionTable& t, uint64_t* checksum) {
  std::string out(kDirsMagic, 8);
  const int level = DppLevelOf(t.frequency);
  PutBinary(&out, level >= 0 ? kLevelTableVersion : kFrequencyTableVersion);
  PutBinary(&out, uint32_t(level >= 0 ? level : t.frequency));
  PutBinary(&out, uint64_t(t.triangles.size()));
  for (size_t i = 0; i < t.triangles.size(); ++i) {
    PutBinary(&out, uint64_t(t.triangles[i]));
    for (int k = 0; k < 3; ++k) PutBinary(&out, t.xyz[i * 3 + k]);
    PutBinary(&out, t.solid_angles[i]);
  }
  const uint64_t sum = AppendChecksum(&out);
  if (checksum) *checksum = sum;
  return out;
}

std::string EncodeHogelSamples(const HogelSamples& s) {
  std::string out(kSampMagic, 8);
  PutBinary(&out, kSampleFileVersion);
  PutBinary(&out, uint32_t(3));
  PutBinary(&out, int32_t(s.col));
  PutBinary(&out, int32_t(s.row));
  PutBinary(&out, uint64_t(s.rgb.size() / 3));
  PutBinary(&out, s.table_checksum);
  out.append(reinterpret_cast<const char*>(s.rgb.data()), s.rgb.size() * sizeof(float));
  AppendChecksum(&out);
  return out;
}

DirectionTable DecodeDirectionTable(std::string bytes, const std::string& path, uint64_t* checksum) {
  BinaryReader r(path, bytes);
  const uint32_t version = r.CheckMagic(kDirsMagic, "direction-table", kFrequencyTableVersion);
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
  r.CheckPayloadAndChecksum(count * kDirRecord);
  for (uint64_t i = 0; i < count; ++i) {
    t.triangles.push_back(int64_t(r.Get<uint64_t>("a record")));
    for (int k = 0; k < 3; ++k) t.xyz.push_back(r.Get<float>("a record"));
    t.solid_angles.push_back(r.Get<double>("a record"));
  }
  if (checksum) std::memcpy(checksum, r.Bytes().data() + r.Bytes().size() - 8, 8);
  return t;
}

HogelSamples DecodeHogelSamples(std::string bytes, const std::string& path) {
  BinaryReader r(path, bytes);
  r.CheckMagic(kSampMagic, "light-field sample", kSampleFileVersion);
  HogelSamples s;
  uint32_t channels = r.Get<uint32_t>("the channel count");
  if (channels != 3) r.Fail("has " + std::to_string(channels) + " channels; expected 3");
  s.col = r.Get<int32_t>("the column");
  s.row = r.Get<int32_t>("the row");
  uint64_t count = r.Get<uint64_t>("the count");
  s.table_checksum = r.Get<uint64_t>("the table checksum");
  if (count > (uint64_t(20) << 18)) r.Fail("count " + std::to_string(count) + " is impossible");
  r.CheckPayloadAndChecksum(count * 3 * sizeof(float));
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
