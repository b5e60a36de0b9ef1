#include "formats/lightfield.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/binary.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/geodesic.h"
#include "common/hash.h"
#include "common/leaf_model.h"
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
  const bool leaves = !s.leaf_starts.empty(), sloped = !s.leaf_gradients.empty();
  if (sloped) {
    if (!leaves || s.leaf_gradients.size() != s.SeveralDirectionLeaves() * 9)
      throw std::logic_error("light-field samples: gradients for leaves that do not have them");
  }
  std::string out(kSampMagic, 8);
  PutBinary(&out, !leaves  ? kSampleFileVersion
                  : sloped ? kLeafSampleFileVersion
                           : kConstantLeafFileVersion);
  PutBinary(&out, uint32_t(3));
  PutBinary(&out, int32_t(s.col));
  PutBinary(&out, int32_t(s.row));
  PutBinary(&out, uint64_t(leaves ? s.directions : s.rgb.size() / 3));
  PutBinary(&out, s.table_checksum);
  if (leaves) {
    PutBinary(&out, uint64_t(s.leaf_starts.size()));
    if (sloped) PutBinary(&out, uint64_t(s.leaf_gradients.size() / 9));
    out.append(reinterpret_cast<const char*>(s.leaf_starts.data()),
               s.leaf_starts.size() * sizeof(uint32_t));
    out.append(reinterpret_cast<const char*>(s.leaf_levels.data()), s.leaf_levels.size());
  }
  out.append(reinterpret_cast<const char*>(s.rgb.data()), s.rgb.size() * sizeof(float));
  out.append(reinterpret_cast<const char*>(s.leaf_gradients.data()),
             s.leaf_gradients.size() * sizeof(float));
  AppendChecksum(&out);
  return out;
}

std::vector<float> HogelSamples::PerDirection(const DirectionTable& table) const {
  if (leaf_starts.empty()) return rgb;
  if (table.xyz.size() != size_t(directions) * 3) {
    throw std::invalid_argument("light-field samples of " + std::to_string(directions) +
                                " directions with a table of " +
                                std::to_string(table.xyz.size() / 3));
  }
  std::vector<float> out(size_t(directions) * 3);
  size_t sloped = 0;
  ForEachLeaf([&](size_t i, size_t first, size_t end) {
    const bool several = !leaf_gradients.empty() && end - first > 1;
    FillLeaf(&rgb[i * 3], several ? &leaf_gradients[9 * sloped++] : nullptr, 3, table.xyz.data(),
             first, end, out.data());
  });
  return out;
}

size_t HogelSamples::SeveralDirectionLeaves() const {
  size_t several = 0;
  ForEachLeaf([&](size_t, size_t first, size_t end) { several += end - first > 1; });
  return several;
}

std::vector<uint8_t> HogelSamples::LevelPerDirection() const {
  std::vector<uint8_t> out(leaf_starts.empty() ? 0 : size_t(directions));
  ForEachLeaf([&](size_t i, size_t first, size_t end) {
    std::fill(out.begin() + long(first), out.begin() + long(end), leaf_levels[i]);
  });
  return out;
}

DirectionTable DecodeDirectionTable(std::string bytes, const std::string& path,
                                    uint64_t* checksum) {
  BinaryReader r(path, bytes);
  const uint32_t version = r.CheckMagic(kDirsMagic, "direction-table", kFrequencyTableVersion);
  DirectionTable t;
  const uint32_t resolution =
      r.Get<uint32_t>(version == kLevelTableVersion ? "the level" : "the frequency");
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
      r.Fail("frequency " + std::to_string(resolution) +
             " is a power of two, which version 1 says as level " +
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
  const uint32_t version = r.CheckMagic(kSampMagic, "light-field sample", kLeafSampleFileVersion);
  HogelSamples s;
  uint32_t channels = r.Get<uint32_t>("the channel count");
  if (channels != 3) r.Fail("has " + std::to_string(channels) + " channels; expected 3");
  s.col = r.Get<int32_t>("the column");
  s.row = r.Get<int32_t>("the row");
  uint64_t count = r.Get<uint64_t>("the count");
  s.table_checksum = r.Get<uint64_t>("the table checksum");
  if (count > (uint64_t(20) << 18)) r.Fail("count " + std::to_string(count) + " is impossible");
  uint64_t values = count;
  uint64_t sloped = 0;
  if (version >= kConstantLeafFileVersion) {
    s.directions = count;
    values = r.Get<uint64_t>("the leaf count");
    if (values < 1 || values > count) {
      r.Fail("holds " + std::to_string(values) + " leaves for " + std::to_string(count) +
             " directions; expected 1.." + std::to_string(count));
    }
    if (version == kLeafSampleFileVersion) {
      sloped = r.Get<uint64_t>("the sloped-leaf count");
      if (sloped > values) {
        r.Fail("holds " + std::to_string(sloped) + " sloped leaves of " + std::to_string(values));
      }
    }
    r.CheckPayloadAndChecksum(values * (4 + 1 + 3 * sizeof(float)) + sloped * 9 * sizeof(float));
    r.GetArray(values, "the leaf starts", &s.leaf_starts);
    r.GetArray(values, "the leaf levels", &s.leaf_levels);
    for (size_t i = 0; i < s.leaf_starts.size(); ++i) {
      if (i == 0 ? s.leaf_starts[0] != 0 : s.leaf_starts[i] <= s.leaf_starts[i - 1]) {
        r.Fail("leaf " + std::to_string(i) + " starts at direction " +
               std::to_string(s.leaf_starts[i]) +
               "; expected 0 for the first and increasing starts");
      }
      if (s.leaf_starts[i] >= count) {
        r.Fail("leaf " + std::to_string(i) + " starts at direction " +
               std::to_string(s.leaf_starts[i]) + ", past the " + std::to_string(count) +
               " directions");
      }
      if (s.leaf_levels[i] > kMaxDppLevel) {
        r.Fail("leaf " + std::to_string(i) + " has level " + std::to_string(s.leaf_levels[i]) +
               "; expected 0.." + std::to_string(kMaxDppLevel));
      }
    }
  } else {
    r.CheckPayloadAndChecksum(count * 3 * sizeof(float));
  }
  r.GetArray(values * 3, "the samples", &s.rgb);
  if (version == kLeafSampleFileVersion) {
    const uint64_t several = s.SeveralDirectionLeaves();
    if (several != sloped) {
      r.Fail("announces " + std::to_string(sloped) + " sloped leaves, but " +
             std::to_string(several) + " leaves cover two directions or more");
    }
    r.GetArray(sloped * 9, "the leaf gradients", &s.leaf_gradients);
  }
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
  return DecodeDirectionTable(ReadInputFile(path, kMaxFileBytes, "direction table"), path,
                              checksum);
}

HogelSamples ReadHogelSamples(const std::string& path) {
  return DecodeHogelSamples(ReadInputFile(path, kMaxFileBytes, "light-field sample file"), path);
}

}  // namespace hogel
