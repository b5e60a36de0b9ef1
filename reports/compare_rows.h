// The rows of `hogel report compare` (reports/compare.h): one configuration's cost and its
// accuracy as the viewer's eyes see it, the report they make, and the measures taken on them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "formats/stats_file.h"
#include "pipeline/method_options.h"

namespace hogel {

// Mean, smallest and largest of a measure over the eyes.
struct Spread {
  double mean = 0, min = 0, max = 0;
  static Spread Of(const std::vector<double>& values);
};

struct CompareRow {
  std::string name;
  MethodOptions method;
  RunStats stats;
  std::vector<double> eye_psnr_db, eye_ssim;  // per eye: sub-hogel view against ground truth
  Spread psnr, ssim;
  double view_psnr_db = 0;  // = psnr.mean
  Spread psnr_vs_floor;     // the views against the floor's views: fidelity to an ideal print
  std::vector<double> eye_over_floor_db;  // per eye: the cost over the floor (reports/compare.h)
  Spread over_floor_db;
  double floor_gap_db = 0;   // = over_floor_db.mean
  double hogel_psnr_db = 0;  // probe hogel images against the direct run's
  int64_t samples = 0;  // lines set up (traced + culled), or lattice samples for orthogonal planes
  bool pareto = false;  // no other configuration is as close to the floor and cheaper in samples
  std::optional<double> simplify_detail;  // the configuration simplified the mesh
};

struct CompareReport {
  std::vector<CompareRow> rows;  // the configurations, then the direct reference
  std::vector<glm::dvec3> eyes;
  int subsamples = 0;
  std::vector<double> floor_psnr_db, floor_ssim;  // per eye: the printer floor against ground truth
  Spread floor_psnr, floor_ssim_spread;
  int floor_supersample = 0;
  bool floor_converged = false;
  // The cheapest configuration (in samples) whose mean cost over the floor is at most 0.5 dB, or
  // -1.
  int cheapest_near_floor = -1;
  // The same within kCloseToFloorDb, where reconstruction quality decides.
  int cheapest_close_to_floor = -1;
  // Configurations the job's printer refused (name, message): not run, named on the page.
  std::vector<std::pair<std::string, std::string>> refused;
};

// Two configurations' per-eye PSNR differences (a - b) and whether they are larger than the
// spread: every eye agrees on the sign (the interval over the eyes excludes 0).
struct PairedDifference {
  Spread db;
  bool beyond_spread = false;
};
PairedDifference ComparePaired(const std::vector<double>& a, const std::vector<double>& b);

// The cost over the floor in dB from a configuration's PSNR against the floor's views and the
// floor's PSNR against ground truth (pipeline/viewer_model.h, CostOverFloorDb).
double CostOverFloorFromPsnr(double psnr_vs_floor_db, double floor_psnr_db);

// Within this many dB of the floor counts as reaching it.
inline constexpr double kNearFloorDb = 0.5;
inline constexpr double kCloseToFloorDb = 0.1;
// The row with the fewest samples whose mean cost over the floor is at most `db`, or -1.
int CheapestWithin(const std::vector<CompareRow>& rows, double db);

}  // namespace hogel
