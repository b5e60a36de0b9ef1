#include "reports/compare_rows.h"

#include <algorithm>
#include <cmath>

#include "pipeline/viewer_model.h"

namespace hogel {

Spread Spread::Of(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  return s;
}

PairedDifference ComparePaired(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d.push_back(a[i] - b[i]);
  PairedDifference p;
  p.db = Spread::Of(d);
  p.beyond_spread = !d.empty() && (p.db.min > 0 || p.db.max < 0);
  return p;
}

int CheapestWithin(const std::vector<CompareRow>& rows, double db) {
  int best = -1;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].floor_gap_db <= db && (best < 0 || rows[i].samples < rows[size_t(best)].samples))
      best = int(i);
  }
  return best;
}

double CostOverFloorFromPsnr(double psnr_vs_floor_db, double floor_psnr_db) {
  // PSNR = -10 log10(MSE) with peak 1.
  return CostOverFloorDb(std::pow(10.0, -psnr_vs_floor_db / 10),
                         std::pow(10.0, -floor_psnr_db / 10));
}

}  // namespace hogel
