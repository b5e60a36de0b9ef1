// A printed hologram as the preview sees it: only what a print job wrote — manifest.json (the
// geometry and every file), the hogel files, and job.resolved.toml (for ground truth). Opening it
// checks that every hogel of the grid has a file of the recorded size; decoding checks every image
// against the geometry. Problems name the file and the hogel index.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/image.h"
#include "printers/geometry.h"
#include "printers/profile.h"

namespace hogel {

class PrintedHologram {
 public:
  // Throws InputError naming the folder / file / hogel when something is missing or inconsistent.
  static PrintedHologram Open(const std::string& dir);

  const std::string& Dir() const { return dir_; }
  const HogelGrid& Grid() const { return grid_; }
  const Window& CanonicalWindow() const { return window_; }  // W x H over the printer's fov
  const std::string& Method() const { return method_; }

  // The canonical (unoriented) image of a hogel in linear light. Thread-safe.
  ImageF DecodeHogel(HogelIndex h) const;
  // The file holding hogel h and its page (0 for per-hogel files).
  std::pair<std::string, int> FileOf(HogelIndex h) const;

 private:
  std::string dir_;
  HogelGrid grid_;
  Window window_;
  Orientation orientation_;
  int file_w_ = 0, file_h_ = 0;
  bool linear_ = false;  // EXR: linear half; otherwise sRGB integers
  std::string method_;
  std::map<std::pair<int, int>, std::pair<std::string, int>> files_;  // (col, row) -> path, page
};

}  // namespace hogel
