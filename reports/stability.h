// `hogel report stability`: the parameters where methods break down — fields of view towards
// 180 degrees, very low and very high levels and resolutions, scenes far from the plate or beside
// it — and what happens: counts, accuracy proxies, refusals. Every configuration is a Job built
// in code (jobs/job.h JobFor) that goes through the checks a job file's reader makes
// (JobProblems), the planner and (for the small ones) the runner; refusals are their messages.
#pragma once

#include <string>
#include <vector>

namespace hogel {

struct StabilityRow {
  std::string group;   // "fov", "level", "resolution", "scene", "refusal"
  std::string config;  // what was asked
  bool refused = false;
  std::string outcome;               // the counts, or the refusal message
  double x = 0, y2pp = 0, ydpp = 0;  // chart data where it applies
};

std::vector<StabilityRow> RunStabilityReport(const std::string& dir);

}  // namespace hogel
