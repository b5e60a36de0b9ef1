// What a viewer sees: views of a printed hologram from eye positions, the same views straight from
// the scene (ground truth), and how far apart they are.
//
// The viewer model (pipeline/viewer_model.h) resolves inside hogels: K x K view pixels per hogel
// (K = `subsamples`), each looking at its point of the hogel's aperture; K = 1 is one pixel per
// hogel at its centre. A pupil of diameter D averages a fixed set of eye points over a disc in the
// plane z = eye.z.
//
// Ground truth traces the scene along the same lines (through x toward q), dark outside the window
// too. The printer floor is the same view of an ideal print of the same printer: every printed
// pixel the average radiance over its pencil from the hogel centre (the `direct` method,
// supersampled until doubling the supersampling changes the view's PSNR against ground truth by
// less than 0.1 dB), quantised like the printed files (`levels`: 255 or 65535 sRGB codes, 0 for
// linear half floats, left as they are). A configuration's distance from the floor is what its
// sampling, resampling and encoding lose; the floor's distance from ground truth is what the
// printer's hogel pitch and window cannot show.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "common/image.h"
#include "common/progress.h"
#include "pipeline/ray_scene.h"
#include "pipeline/viewer_model.h"
#include "preview/hologram.h"

namespace hogel {

struct ViewOptions {
  double pupil_mm = 0;     // 0: a pinhole eye
  int pupil_samples = 16;  // points over the pupil when pupil_mm > 0
  int subsamples = 1;      // K: view pixels per hogel along each axis
  int pyramid_factor = 1;  // read the run's 1/f preview-pyramid level instead of the files (1)
};

// What `hogel preview` and the reports use unless told otherwise.
inline constexpr int kDefaultSubsamples = 8;
inline constexpr int kMaxSubsamples = 64;

// Deterministic points over the pupil (a sunflower spiral), or the eye itself.
std::vector<glm::dvec3> PupilPoints(const glm::dvec3& eye, const ViewOptions& options);

// The preview pyramid (formats/pyramid.h). Reading a hogel's 1/f level instead of its file
// blurs the directions it shows by f pixels. An angular blur e smears what a hogel shows of a
// point at distance z from the plate over e * z. The level may be read when f times the window's
// centre pixel (its largest, in radians) times the scene's largest |z| is at most pitch / K' with
// K' = max(K, kDefaultSubsamples): within a view pixel of the default viewer model or of a finer
// one. (Not of a coarser one: a view of one pixel per hogel point-samples each hogel image, and
// blur that stays within its 2 mm still changes those samples where the surface has detail: on
// the seed printer's duck, views read from the 1/16 level (a 0.7 mm blur) agree with views read
// from the files at 28 dB PSNR and lose 6 dB against ground truth at one pixel per hogel; from
// the 1/4 level (0.17 mm) they agree at 35-36 dB.) This
// picks the coarsest such level the run wrote, or 1 (the files); `reason` says why, with the
// numbers.
int PyramidFactorFor(const PrintedHologram& hologram, int subsamples, std::string* reason);

// One view per eye (linear RGB, nx K x ny K), decoding each hogel once for all eyes. Parallel over
// hogels; progress counts hogels. With options.pyramid_factor > 1 each hogel's pyramid level is
// read instead of its file; where that level is missing, altered or undecodable the file is read
// and `fallbacks` (if given) gets what was wrong, one line per such hogel.
std::vector<ImageF> SynthesizeViews(const PrintedHologram& hologram,
                                    const std::vector<glm::dvec3>& eyes, const ViewOptions& options,
                                    Progress* progress,
                                    std::vector<std::string>* fallbacks = nullptr);

// The same views traced from the scene.
std::vector<ImageF> GroundTruthViews(const RayScene& scene, const HogelGrid& grid,
                                     const Window& window, const std::vector<glm::dvec3>& eyes,
                                     const ViewOptions& options);

// The printer floor at a fixed supersampling: the views of an ideal print, each printed pixel the
// mean of supersample^2 lines over its pencil from the hogel centre (pipeline/window_tracer.h).
// Only the pixels the eyes see are traced. `lines` (optional) counts the lines traced.
std::vector<ImageF> PrinterFloorViews(const RayScene& scene, const HogelGrid& grid,
                                      const Window& window, const std::vector<glm::dvec3>& eyes,
                                      const ViewOptions& options, int supersample, int levels,
                                      int64_t* lines = nullptr);

// The floor's views and how its supersampling converged (pipeline/viewer_model.h).
struct PrinterFloor : FloorConvergence {
  std::vector<ImageF> views;
};
// Doubles the supersampling from 1 until the mean view PSNR against `truths` changes by less than
// kFloorConvergedDb (or kMaxFloorSupersample is reached); returns the finer of the last two.
PrinterFloor ComputePrinterFloor(const RayScene& scene, const HogelGrid& grid, const Window& window,
                                 const std::vector<glm::dvec3>& eyes, const ViewOptions& options,
                                 const std::vector<ImageF>& truths, int levels);
struct ViewMetrics {
  double psnr_db = 0;  // on sRGB-encoded values, peak 1 (infinite when identical: reported 99)
  double ssim = 0;     // mean SSIM of the sRGB luma, 7 x 7 windows
  double max_abs = 0;  // largest sRGB difference of any channel, 0..1
};
ViewMetrics CompareViews(const ImageF& view, const ImageF& truth);
// PSNR of two linear images of the same size, compared as sRGB-encoded values with peak 1 (99 dB
// when identical): the PSNR of CompareViews, for any image (views or hogel images).
double SrgbPsnr(const ImageF& a, const ImageF& b);
// |view - truth| (largest channel, sRGB) x gain, as a grey image.
ImageF ErrorMap(const ImageF& view, const ImageF& truth, float gain);

}  // namespace hogel
