#include "printers/geometry.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace hogel {

Window Window::FromFov(double fov_x_deg, double fov_y_deg, int w, int h) {
  const double deg = M_PI / 180.0;
  return {std::tan(0.5 * fov_x_deg * deg), std::tan(0.5 * fov_y_deg * deg), w, h};
}

glm::dvec2 Window::TanToPixel(glm::dvec2 t) const {
  glm::dvec2 size = PixelSizeTan();
  return {(t.x + tan_half_x) / size.x - 0.5, (tan_half_y - t.y) / size.y - 0.5};
}

}  // namespace hogel
