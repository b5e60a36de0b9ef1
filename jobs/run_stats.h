// A run's stats from the stages that produce them: each stage hands over its totals whole, and
// the one place that says which stats field each of its counters is, is here. Also the summary a
// finished run prints.
#pragma once

#include <string>

#include "formats/hogel_writer.h"
#include "formats/stats_file.h"
#include "jobs/method_planner.h"
#include "pipeline/method.h"
#include "pipeline/ortho.h"
#include "pipeline/render.h"
#include "scene/scene.h"

namespace hogel {

// The scene as loaded: triangles, spheres, warnings, and what simplification did.
void RecordScene(const SceneDesc& scene, RunStats* s);
// What the method says about itself (traced window, tables, DPP selection).
void RecordMethod(const MethodReport& r, const MethodOptions& options, RunStats* s);
// The render loop's counts and thread times, adaptive DPP's among them, and (orthogonal planes)
// the lattice; `adaptive_levels` is how many levels adaptive DPP records (0 when it is off).
void RecordRender(const OrthoTotals& totals, size_t adaptive_levels, RunStats* s);
// The files the writer wrote.
void RecordOutput(const WriterTotals& w, RunStats* s);
// What the method planner (name = "auto") chose, measured and said.
void RecordPlanner(const PlannerResult& r, RunStats* s);

// "done: N hogels ... -> DIR" and a line per optional part, for the stage log.
std::string RunSummary(const RunStats& s, const std::string& dir);

}  // namespace hogel
