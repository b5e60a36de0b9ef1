// `hogel preview`: views, ground truth and metrics, sweeps with their contact sheet, animation,
// tables and page, and single hogel images, from a finished print job's output folder.
#pragma once

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "common/image.h"
#include "preview/views.h"

namespace hogel {

struct PreviewOptions {
  std::string dir;                // the output folder of a finished `hogel run`
  std::optional<glm::dvec3> eye;  // hologram frame, mm (default: on axis, 4 plate widths away)
  double pupil_mm = 0;
  int pupil_samples = 16;
  int subsamples = kDefaultSubsamples;  // view pixels per hogel along each axis
  int scale = 0;                        // image pixels per view pixel; 0 = about 512 px wide
  std::string output;                   // the view image (default OUTDIR/preview.png)
  bool truth = true;                    // also render ground truth from job.resolved.toml
  bool floor = true;                    // with truth: also the printer floor (preview/views.h)
  bool verify = true;                   // check hogel files against the manifest's checksums
  bool allow_missing = false;           // a partial output: hogels without files are dark
  bool exact = false;                   // read the hogel files, never the preview pyramid
  int pyramid = 0;                      // read this pyramid level (1/f; 1 = the files), not the
                                        // one the rule picks (0)
  bool sweep = false;
  double distance_mm = 0;  // sweep distance (default as the eye)
  int sweep_columns = 7, sweep_rows = 5;
  std::string sweep_dir;            // default OUTDIR/preview
  std::optional<HogelIndex> hogel;  // show one hogel image instead
  bool show_progress = true;
};

// Runs the preview; prints what it wrote and the metrics. Throws InputError / RuntimeError.
void RunPreview(const PreviewOptions& options);

}  // namespace hogel
