// Preview outputs: view images (upscaled, sRGB PNG), contact sheets, animated GIF sweeps and a
// self-contained HTML page. Each is written atomically as `name` in a folder reached through
// OutputDir, so that nothing is written through a link planted below a run's output folder.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/image.h"
#include "formats/output_dir.h"
#include "preview/views.h"

namespace hogel {

// `scale` pixels per hogel (nearest), sRGB 8-bit PNG.
void WriteViewPng(const OutputDir& dir, const std::string& name, const ImageF& view, int scale);
// Views in a grid of `columns`, 2 px dark gaps.
void WriteContactSheet(const OutputDir& dir, const std::string& name,
                       const std::vector<ImageF>& views, int columns, int scale);
// An animated GIF, one frame per view, looping.
void WriteSweepGif(const OutputDir& dir, const std::string& name, const std::vector<ImageF>& views,
                   int scale, int fps);

struct SweepEntry {
  glm::dvec3 eye;
  double angle_x_deg = 0, angle_y_deg = 0, angle_deg = 0;  // from the plate normal
  bool has_truth = false;
  ViewMetrics metrics;  // the view against ground truth
  bool has_floor = false;
  ViewMetrics floor_metrics;  // the printer floor against ground truth
};
// metrics.csv and metrics.json.
void WriteSweepTables(const OutputDir& dir, const std::vector<SweepEntry>& entries,
                      const std::string& method);
// index.html: the views embedded as data URIs; moving the pointer over the page moves the eye
// across the viewing zone (columns x rows of precomputed views). Opening it with "#selftest"
// dispatches pointer events and records the result in the DOM (for headless tests).
void WriteSweepPage(const OutputDir& dir, const std::string& name, const std::vector<ImageF>& views,
                    const std::vector<SweepEntry>& entries, int columns, int rows, int scale,
                    const std::string& title);

}  // namespace hogel
