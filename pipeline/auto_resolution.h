// Depth-driven resolution: the traced angular spacing beyond which the hologram cannot show more.
//
// The hogel grid already misplaces every line by up to half a pitch: a viewer sees hogel p's
// light as if it left p's centre, wherever in p's aperture it really passes. A surface point at
// depth z from the plate, sampled at an angular spacing of dt, is misplaced by about |z| dt / 2.
// Sampling finer than where that matches the half-pitch, |z| dt / 2 = pitch / 2, cannot be seen:
//
//     dt = pitch / (detail * |z|max)      (radians; a larger detail samples finer)
//
// and the 2PP window is the one whose pixel spacing in window coordinates (the tangent plane, so
// the spacing at the centre, the window's coarsest) is dt: M = ceil(2 tan(fovx/2) / dt), N alike,
// clamped between the job's min_window (at least 2 x 2) and the printer's W x H. DPP's frequency is
// the seed's match to that window (MatchFrequency).
//
// |z|max is the largest distance from the plate of what the hologram shows: the scene's bounding
// box, refined by a pre-pass that traces a coarse window (64 columns) from up to 5 x 5 hogels
// spread over the grid and takes the depth of every surface it meets. A pre-pass that meets
// nothing leaves the bounding box's value. It can miss objects smaller than its own spacing at
// their depth; min_window bounds the result from below. View-dependent shading (highlights) is not
// depth: a flat scene on the plate gets the coarsest window whatever its materials.
#pragma once

#include <string>
#include <vector>

#include "pipeline/ray_scene.h"
#include "printers/geometry.h"
#include "pipeline/method_options.h"

namespace hogel {


struct AutoResolutionInput {
  HogelGrid grid;
  Window printer;
  double detail = kDefaultDetail;
  int min_window_x = 0, min_window_y = 0;  // 0: none (2 x 2)
};

struct AutoResolution {
  double box_z_min = 0, box_z_max = 0;  // the scene's bounding box, mm from the plate
  int prepass_hogels = 0;
  int prepass_window_x = 0, prepass_window_y = 0;
  int64_t prepass_lines = 0, prepass_hits = 0;
  double seen_z_min = 0, seen_z_max = 0;  // what the pre-pass met (when prepass_hits > 0)
  double depth_mm = 0;                    // |z|max used
  double spacing_rad = 0;                 // dt before clamping (infinite when depth_mm is 0)
  int window_x = 0, window_y = 0;         // the chosen 2PP window
  bool clamped_to_min = false, clamped_to_printer = false;
  int dpp_frequency = -1;  // MatchFrequency(window)
  // One line each: the depth range, the spacing, the window, the DPP frequency, against the
  // printer.
  std::vector<std::string> Explain(const AutoResolutionInput& in) const;
};

// The window (and DPP level) for `in`, from the scene's depth. Deterministic: the pre-pass is a
// fixed set of lines, its result independent of the thread count.
AutoResolution ChooseResolution(const RayScene& scene, const AutoResolutionInput& in);

// The formula alone (for tests and plan): the window for a given |z|max.
void WindowForDepth(double depth_mm, const AutoResolutionInput& in, AutoResolution* out);

}  // namespace hogel
