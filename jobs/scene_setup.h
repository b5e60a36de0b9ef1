// From a job's [scene] and [[lights]] to the scene description the renderer traces.
#pragma once

#include "jobs/job.h"
#include "scene/scene.h"

namespace hogel {

// Imports or builds the scene, places it in the hologram frame and adds lights and background.
// Throws InputError for a missing, corrupt, empty or non-finite scene.
// `simplify` false skips scene.simplify (for callers that only need what the import found).
SceneDesc BuildScene(const Job& job, bool simplify = true);
// scene.simplify, as BuildScene applies it: each mesh to its bound, in mesh order
// (deterministic); nothing when the job does not request it. Fills scene->simplify.
void SimplifyScene(const Job& job, SceneDesc* scene);
// scene.simplify = "auto": the error bound (mm) for a mesh whose box (hologram mm) is `box`:
// detail × max(pitch / 2, Δθ × depth). Δθ is the printer's angular pixel spacing at the window
// centre on its finer axis (min over x, y of 2·tan(fov / 2) / pixels, radians); depth is the
// box's smallest distance from the plate (0 when it straddles z = 0). A hologram shows nothing
// finer than a hogel pitch at the plate, nor than Δθ × depth away from it.
double SimplifyBoundMm(const PrinterProfile& printer, const Bounds& box, double detail);
// "T0 -> T1 triangles (bound B mm, reached E mm, S s)": one line for logs and plan.
std::string FormatSimplify(const SimplifySummary& s, int64_t triangles_after);
// The job hash (JobHash), with the texture files found by loading the scene.
std::string JobHashWithScene(const Job& job);

}  // namespace hogel
