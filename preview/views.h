// What a viewer sees: views of a printed hologram from eye positions, the same views straight from
// the scene (ground truth), and how far apart they are.
//
// A view has one pixel per hogel (col, row). From an eye point q, hogel p is seen along
// d = normalize(q - p): its printed image is sampled at d's window coordinates (bilinear; outside
// the printer window the hogel is dark). A pupil of diameter D averages a fixed set of points over
// a disc in the plane z = eye.z. Ground truth traces the same lines through the scene, dark
// outside the window too, so the difference measures what the sampling, resampling and encoding
// lose, not the printer's field of view.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "common/image.h"
#include "common/progress.h"
#include "pipeline/ray_scene.h"
#include "preview/hologram.h"

namespace hogel {

struct ViewOptions {
  double pupil_mm = 0;     // 0: a pinhole eye
  int pupil_samples = 16;  // points over the pupil when pupil_mm > 0
};

// Deterministic points over the pupil (a sunflower spiral), or the eye itself.
std::vector<glm::dvec3> PupilPoints(const glm::dvec3& eye, const ViewOptions& options);

// One view per eye (linear RGB, nx x ny), decoding each hogel once for all eyes. Parallel over
// hogels; progress counts hogels.
std::vector<ImageF> SynthesizeViews(const PrintedHologram& hologram,
                                    const std::vector<glm::dvec3>& eyes,
                                    const ViewOptions& options, Progress* progress);

// The same views traced from the scene.
std::vector<ImageF> GroundTruthViews(const RayScene& scene, const HogelGrid& grid,
                                     const Window& window, const std::vector<glm::dvec3>& eyes,
                                     const ViewOptions& options);

struct ViewMetrics {
  double psnr_db = 0;   // on sRGB-encoded values, peak 1 (infinite when identical: reported 99)
  double ssim = 0;      // mean SSIM of the sRGB luma, 7 x 7 windows
  double max_abs = 0;   // largest sRGB difference of any channel, 0..1
};
ViewMetrics CompareViews(const ImageF& view, const ImageF& truth);
// PSNR of two linear images of the same size, compared as sRGB-encoded values with peak 1 (99 dB
// when identical): the PSNR of CompareViews, for any image (views or hogel images).
double SrgbPsnr(const ImageF& a, const ImageF& b);
// |view - truth| (largest channel, sRGB) x gain, as a grey image.
ImageF ErrorMap(const ImageF& view, const ImageF& truth, float gain);

}  // namespace hogel
