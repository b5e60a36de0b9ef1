// `hogel report sample-counts`: seed Tables 6.1 and 6.2, analytic and measured on the real
// direction sets.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "printers/profile.h"

namespace hogel {

struct Table61Row {
  double fov_deg = 0;
  double n2_omega = 0;       // N^2 * omega_max = 4 tan^2(fov/2)
  double d_omega_seed = 0;   // D * omega_max = 2 fov sin(fov/2)
  double d_omega_exact = 0;  // D * omega_max = 4 asin(sin^2(fov/2))
  double ratio_seed = 0, ratio_exact = 0;
  // Measured: a square printer window of `grid` x `grid` pixels, the 2PP grid the same, the DPP
  // frequency the seed's rule picks (any n), its window and cone selections; and the window
  // selection at the level the rule picks over levels only, as the seed did.
  int frequency = -1, level = -1;
  int64_t n2 = 0, d_window = 0, d_cone = 0, d_window_level = 0;
  double ratio_window = 0, ratio_cone = 0, ratio_window_level = 0;
};
std::vector<Table61Row> Table61(int grid);

struct Table62Row {
  double fov_x_deg = 0, fov_y_deg = 0;  // 1280 x 1024 square pixels: fov_y follows fov_x
  double saving_2pp = 0;                // 1 - mean cos over the 2PP window directions
  double saving_dpp = 0;                // the same over the DPP samples inside the window
};
std::vector<Table62Row> Table62(int width, int height, int dpp_frequency);

// Writes index.html (+ CSV/JSON/SVG) into `dir`; with a printer, a section for its own window.
void WriteSampleCountsReport(const std::string& dir, const std::optional<PrinterProfile>& printer);

}  // namespace hogel
