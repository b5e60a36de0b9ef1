// Kept DPP light fields: the raw per-hogel samples and their direction table, so one render can be
// resampled to another printer window or previewed without tracing again.
//
// Both files are little-endian, versioned and checksummed:
//
//   directions.hdt   magic "HGLDIRS\0" (8 bytes) | u32 version | u32 resolution | u64 count D |
//                    D records of { u64 triangle index, f32 x, f32 y, f32 z, f64 solid angle sr } |
//                    u64 XXH3-64 of all preceding bytes
//   <hogel>.hls      magic "HGLSAMP\0" | u32 version | u32 channels = 3 | i32 col | i32 row |
//                    u64 count D | u64 checksum of the direction table it belongs to |
//                    version 1: D * channels f32 linear radiances, in the table's order;
//                    version 2 (adaptive DPP, constant leaves): u64 leaves K | K u32 starts |
//                    K u8 levels | K * channels f32;
//                    version 3 (adaptive DPP, affine leaves): u64 leaves K | u64 sloped
//                    leaves S | K u32 starts | K u8 levels | K * channels f32 | S * 9 f32;
//                    then, for all:
//                    u64 XXH3-64 of all preceding bytes
//
// A version-2 or 3 file holds a hogel's mixed-level leaves (pipeline/adaptive_dpp.h): leaf i is
// the triangle at hierarchy level levels[i] that covers the table's directions [starts[i],
// starts[i+1]) (the last to D). starts[0] = 0 and they increase. In version 2 each direction has
// its leaf's value. In version 3 the value is the leaf's at its first direction, and each leaf
// that covers two directions or more (S of them, in leaf order) has a gradient: its value at a
// direction is affine in the direction's xyz (common/leaf_model.h). Writers use version 1 for
// uniform samples and version 2 for leaves without gradients, so those files are what earlier
// builds wrote, and version 3 for the others.
//
// The direction table's version says what `resolution` is: version 1, the seed's level L
// (frequency 2^L, 0..9); version 2, the geodesic frequency n (1..512). Writers use version 1 when
// the frequency is a power of two, so those files are what earlier builds wrote and read, and
// version 2 only for the frequencies version 1 cannot say.
// Triangle indices are those of pipeline/direction_set.h at that frequency (hierarchical order),
// so the directions can also be recomputed exactly. Readers check the magic ("not a ... file"), the
// version, every size against the bytes present (no trailing bytes) and the checksum ("corrupt").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hogel {

inline constexpr uint32_t kSampleFileVersion = 1;      // one value per direction
inline constexpr uint32_t kConstantLeafFileVersion = 2;  // mixed-level constant leaves
inline constexpr uint32_t kLeafSampleFileVersion = 3;    // mixed-level affine leaves
inline constexpr uint32_t kLevelTableVersion = 1;      // resolution = level
inline constexpr uint32_t kFrequencyTableVersion = 2;  // resolution = frequency

struct DirectionTable {
  int frequency = 1;
  std::vector<int64_t> triangles;
  std::vector<float> xyz;            // 3 per direction
  std::vector<double> solid_angles;  // steradians
  bool operator==(const DirectionTable&) const = default;
};

struct HogelSamples {
  int col = 0, row = 0;
  uint64_t table_checksum = 0;
  std::vector<float> rgb;  // 3 per direction, or with leaves 3 per leaf
  // Mixed-level leaves (version 2); empty for one value per direction.
  uint64_t directions = 0;  // D, with leaves (else rgb.size() / 3)
  std::vector<uint32_t> leaf_starts;
  std::vector<uint8_t> leaf_levels;
  // 9 floats per leaf that covers two directions or more; empty for constant leaves.
  std::vector<float> leaf_gradients;
  bool operator==(const HogelSamples&) const = default;
  // 3 floats per direction: rgb itself, or each leaf's values over the directions it covers
  // (`table` is the direction table the samples belong to).
  std::vector<float> PerDirection(const DirectionTable& table) const;
  // The leaves that cover two directions or more: those that have a gradient in version 3.
  size_t SeveralDirectionLeaves() const;
  // With leaves, each direction's leaf level; else empty.
  std::vector<uint8_t> LevelPerDirection() const;
  // With leaves: calls f(leaf, first, end) for the directions [first, end) of each leaf.
  template <typename F>
  void ForEachLeaf(F&& f) const {
    for (size_t i = 0; i < leaf_starts.size(); ++i) {
      f(i, size_t(leaf_starts[i]),
        i + 1 < leaf_starts.size() ? size_t(leaf_starts[i + 1]) : size_t(directions));
    }
  }
};

// The bytes of the files; `checksum` receives the table's trailing checksum.
std::string EncodeDirectionTable(const DirectionTable& table, uint64_t* checksum = nullptr);
std::string EncodeHogelSamples(const HogelSamples& samples);
// Validate and decode file bytes; throw InputError naming `path` and what is wrong.
DirectionTable DecodeDirectionTable(std::string bytes, const std::string& path,
                                    uint64_t* checksum = nullptr);
HogelSamples DecodeHogelSamples(std::string bytes, const std::string& path);
// Write atomically; return the file's trailing checksum. Throw RuntimeError on I/O failure.
uint64_t WriteDirectionTable(const std::string& path, const DirectionTable& table);
void WriteHogelSamples(const std::string& path, const HogelSamples& samples);
// Read and validate; throw InputError naming the file and what is wrong.
DirectionTable ReadDirectionTable(const std::string& path, uint64_t* checksum = nullptr);
HogelSamples ReadHogelSamples(const std::string& path);

}  // namespace hogel
