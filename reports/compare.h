// `hogel report compare JOB`: one job under a set of sampling configurations — 2PP at several
// window sizes and filters, DPP at several levels and kernels, per-hogel and orthogonal planes,
// and the `direct` reference — accuracy against cost (samples, time, bytes), with the Pareto front,
// the printer floor and the seed's chapter-6 storage/time table.
//
// Accuracy is measured where a viewer sees it: views in the sub-hogel model (preview/views.h,
// kDefaultSubsamples pixels per hogel along each axis) from 9 eyes over the viewing zone (on
// axis, the four edges, the four corners), against ground truth traced from the scene; per
// configuration the mean, min and max over the eyes of PSNR and SSIM. The printer floor (the same
// views of an ideal print) is measured the same way. A configuration's distance from the floor is
// measured against the floor's views, not by subtracting PSNRs (a blurred print can score above
// the floor against ground truth where the steps between hogels dominate the error): its cost over
// the floor is 10 log10(1 + MSE(views, floor) / MSE(floor, truth)) dB per eye, the PSNR it would
// lose against ground truth if its departures from the ideal print added to the floor's own error.
// "Within 0.5 dB of the floor" means a mean cost of at most 0.5 dB. Hogel-image PSNR against the
// direct run's images (9 probe hogels) is the second measure.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "jobs/job.h"
#include "preview/hologram.h"
#include "reports/compare_rows.h"

namespace hogel {

// The configurations for a job's printer (W x H): 2PP at W/8, W/4, W/2 (Lanczos-3) and W/4
// (bilinear, nearest); DPP matched to the same three windows (linear) and W/4 (constant);
// orthogonal planes for 2PP and DPP at W/4; depth-corrected 2PP at W/8 and W/4 and DPP matched to
// W/8; window = "auto" (Lanczos-3) at the default detail, half and twice it, and with the depth
// filter at half the default detail; DPP level = "auto" (linear); the method planner's choice
// (name = "auto", jobs/method_planner.h) at its default target. For a mesh scene, 2PP at W/4
// (Lanczos-3) again with scene.simplify = "auto" at detail 1 and 0.25. Every other configuration,
// the reference and the ground truth use the full mesh, whatever the job says.
// `details`: the detail factors of the auto configurations (empty: kDefaultDetail, half and
// twice it).
// One configuration: a method, and for mesh scenes optionally scene.simplify = "auto" at a detail.
struct CompareConfig {
  std::string name;
  MethodOptions method;
  std::optional<double> simplify_detail;  // set: the mesh simplified (jobs/scene_setup.h)
};
std::vector<CompareConfig> CompareConfigurations(const Job& job,
                                                 const std::vector<double>& details = {});

// Runs (or reuses, when a finished run of the same job hash is there) every configuration and
// the reference into dir/runs/NAME, measures, and writes dir/index.html with CSV/JSON/SVG.
CompareReport RunCompareReport(const Job& job, const std::string& dir, bool show_progress,
                               const std::vector<double>& details = {});

}  // namespace hogel
