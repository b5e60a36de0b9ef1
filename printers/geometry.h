// The fixed geometry conventions (README, "Geometry conventions"), in one place.
//
//  * Hologram frame, millimetres, right-handed: plate z = 0 centred on the origin, viewer at +z,
//    x to the viewer's right, y up.
//  * Hogel (col i, row j), i = 0 at the viewer's left, j = 0 at the top; its centre is
//    x = (i + 1/2 - nx/2) * pitch, y = (ny/2 - j - 1/2) * pitch, z = 0.
//  * A hogel emits toward +z. Direction d has window coordinates (tx, ty) = (d.x/d.z, d.y/d.z).
//  * The W x H hogel image has pixel centres uniform in (tx, ty) over
//    [-tan(fovx/2), tan(fovx/2)] x [-tan(fovy/2), tan(fovy/2)]; column c grows with tx and row 0 is
//    the top (largest ty).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace hogel {

// A planar window of W x H direction samples in front of a hogel.
struct Window {
  double tan_half_x = 1.0;  // tan(fovx / 2)
  double tan_half_y = 1.0;
  int width = 1;
  int height = 1;

  static Window FromFov(double fov_x_deg, double fov_y_deg, int width, int height);
  bool operator==(const Window&) const = default;
  // The same extent over another number of pixels (a 2PP window over the printer's).
  Window WithPixels(int w, int h) const { return Window{tan_half_x, tan_half_y, w, h}; }

  // Window coordinates of the point (c, r) in pixel units, where pixel (c, r)'s centre is at
  // integer (c, r): PixelToTan(c, r) is that pixel's centre direction.
  // Inline (as Direction): the tracers call both once per line.
  glm::dvec2 PixelToTan(double c, double r) const {
    const glm::dvec2 size = PixelSizeTan();
    return {-tan_half_x + (c + 0.5) * size.x, tan_half_y - (r + 0.5) * size.y};
  }
  // Inverse of PixelToTan.
  glm::dvec2 TanToPixel(glm::dvec2 t) const;
  // Unit direction of window coordinates t (d.z > 0).
  static glm::dvec3 Direction(glm::dvec2 t) { return glm::normalize(glm::dvec3(t.x, t.y, 1.0)); }
  // Window coordinates of a direction with d.z > 0.
  static glm::dvec2 ToTan(glm::dvec3 d) { return {d.x / d.z, d.y / d.z}; }
  // Size of one pixel in window coordinates.
  glm::dvec2 PixelSizeTan() const { return {2 * tan_half_x / width, 2 * tan_half_y / height}; }
};

// The hogel grid on the plate.
struct HogelGrid {
  int nx = 1;
  int ny = 1;
  double pitch_mm = 1.0;

  glm::dvec3 Center(int col, int row) const {
    return {(col + 0.5 - nx / 2.0) * pitch_mm, (ny / 2.0 - row - 0.5) * pitch_mm, 0.0};
  }
};

}  // namespace hogel
