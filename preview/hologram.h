// A printed hologram as the preview sees it: only what a print job wrote — manifest.json (the
// geometry and every file), the hogel files, and job.resolved.toml (for ground truth). Opening it
// checks that the geometry is consistent (grid, window, orientation and file size agree) and that
// every hogel of the grid has a file of the recorded size; decoding checks each file's checksum
// against the manifest (unless verification is off) and its image against the geometry. Problems
// name the file and the hogel index.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/image.h"
#include "formats/encode.h"
#include "pipeline/method.h"
#include "printers/geometry.h"
#include "printers/profile.h"

namespace hogel {

// The largest manifest.json the preview reads.
inline constexpr int64_t kMaxManifestFileBytes = int64_t(1) << 30;

// A hogel image as its file holds it (file order, the file's codes), in buffers that are reused
// when it is decoded into again; pixels are converted to canonical linear light one at a time.
class DecodedHogel {
 public:
  // Canonical pixel (c, r) of the W x H window, linear RGB (grey files: the grey value thrice).
  void Linear(int c, int r, float out[3]) const {
    int x, y;
    CanonicalToFile(orientation_, canonical_w_, canonical_h_, c, r, &x, &y);
    const size_t base = (size_t(y) * file_w_ + x) * channels_;
    for (int k = 0; k < 3; ++k) out[k] = Value(base + (channels_ >= 3 ? k : 0));
  }
  int CanonicalWidth() const { return canonical_w_; }
  int CanonicalHeight() const { return canonical_h_; }

 private:
  friend struct HologramDecoder;
  float Value(size_t i) const {
    switch (kind_) {
      case Kind::kCodes8:
        return (*lut8_)[codes8_[i]];
      case Kind::kCodes16:
        return (*lut16_)[codes16_[i]];
      case Kind::kLinear:
        return raw_[i];
      case Kind::kSrgbFloat:
        return SrgbToLinear(raw_[i]);
    }
    return 0.0f;
  }
  enum class Kind { kCodes8, kCodes16, kLinear, kSrgbFloat };
  Kind kind_ = Kind::kCodes8;
  Orientation orientation_;
  int canonical_w_ = 0, canonical_h_ = 0, file_w_ = 0, channels_ = 3;
  std::vector<uint8_t> codes8_;
  std::vector<uint16_t> codes16_;
  std::vector<float> raw_;
  const std::vector<float>* lut8_ = nullptr;  // sRGB code -> linear
  const std::vector<float>* lut16_ = nullptr;
};

class PrintedHologram {
 public:
  // Throws InputError naming the folder / file / hogel when something is missing or inconsistent.
  // `verify`: check every file's XXH3 checksum against the manifest when it is decoded.
  // `allow_missing`: hogels the manifest lists no file for (a partial `hogel merge`) are allowed;
  // Missing() lists them and the views show them dark.
  static PrintedHologram Open(const std::string& dir, bool verify = true,
                              bool allow_missing = false);
  // From manifest text alone, checking its geometry and entries but not the files (for tools
  // and fuzzing). Throws InputError naming DIR/manifest.json.
  static PrintedHologram FromManifest(const std::string& dir, const std::string& text, bool verify,
                                      bool allow_missing = false);
  // Decodes a hogel file's bytes (page `page`) as DecodeHogel does, without the checksum.
  ImageF DecodeBytes(const std::string& bytes, const std::string& path, int page,
                     HogelIndex h) const;
  void DecodeBytesInto(const std::string& bytes, const std::string& path, int page, HogelIndex h,
                       DecodedHogel* out) const;

  const std::string& Dir() const { return dir_; }
  const HogelGrid& Grid() const { return grid_; }
  const Window& CanonicalWindow() const { return layout_.window; }  // W x H over the printer's fov
  MethodKind Method() const { return method_; }
  // The sRGB codes per channel the files hold (255, 65535), or 0 for linear half floats (EXR).
  int QuantizationLevels() const { return layout_.linear ? 0 : (1 << layout_.bit_depth) - 1; }

  // The canonical (unoriented) image of a hogel in linear light. Thread-safe.
  ImageF DecodeHogel(HogelIndex h) const;
  // The same checks and decode, into `out`'s buffers without converting the pixels.
  void DecodeHogelInto(HogelIndex h, DecodedHogel* out) const;
  // Whether the manifest lists a file for hogel h; the hogels it does not (with allow_missing),
  // row by row.
  bool Has(HogelIndex h) const { return files_.count({h.col, h.row}) > 0; }
  const std::vector<HogelIndex>& Missing() const { return missing_; }
  // The file holding hogel h and its page (0 for per-hogel files).
  std::pair<std::string, int> FileOf(HogelIndex h) const;

  // The preview pyramid the run wrote (formats/pyramid.h): its factors, finest first (empty when
  // there is none), and the largest distance of the scene from the plate that it recorded.
  const std::vector<int>& PyramidLevels() const { return pyramid_factors_; }
  double SceneDepthMm() const { return scene_depth_mm_; }
  // Hogel h's level-`factor` image, checked against the manifest's size and (when verifying)
  // checksum, decoded into `out` (canonical, W/factor x H/factor). False, with what is wrong in
  // `why`, when the manifest lists no such file or it is missing, altered or does not decode:
  // the caller then reads the hogel's own file. Thread-safe.
  bool DecodePyramidInto(HogelIndex h, int factor, DecodedHogel* out, std::string* why) const;

 private:
  // Every listed file exists with its recorded size.
  void CheckFiles() const;
  struct File;
  // The whole of file `f` (of hogel h, a `kind` for messages), of the size the manifest records;
  // throws InputError naming it.
  std::string ReadListed(const std::string& path, const File& f, HogelIndex h,
                         const char* kind) const;
  // Throws InputError when `sum` is not the manifest's checksum of `f`; `hint` ends the message.
  static void CheckSum(const std::string& path, const File& f, HogelIndex h, const std::string& sum,
                       const char* hint);

  std::string dir_;
  HogelGrid grid_;
  std::vector<HogelIndex> missing_;
  // How pixels are laid out in the files.
  struct Layout {
    Window window;  // canonical
    Orientation orientation;
    int file_w = 0, file_h = 0;
    bool linear = false;  // EXR: linear half; otherwise sRGB integers
    int bit_depth = 8;
  };
  Layout layout_;
  friend struct HologramDecoder;
  MethodKind method_ = MethodKind::kDirect;
  bool verify_ = true;
  struct File {
    std::string path;  // relative
    int page = 0;
    int64_t bytes = 0;
    std::string xxh3;
  };
  std::map<std::pair<int, int>, File> files_;  // (col, row) -> its file
  std::vector<int> pyramid_factors_;
  double scene_depth_mm_ = 0;
  std::map<std::tuple<int, int, int>, File> pyramid_;  // (col, row, factor) -> its level file
  // Multi-page files are verified once, then decoded page by page from disk.
  struct Verified {
    std::mutex mutex;
    std::set<std::string> paths;
  };
  std::shared_ptr<Verified> verified_ = std::make_shared<Verified>();
};

}  // namespace hogel
