#include "avpuppet/avatar/mouth_shade.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace avp::avatar {

MouthAperture ApertureOf(std::span<const gltf::Vec3> inner_edge_mm) {
  if (inner_edge_mm.empty()) throw std::invalid_argument("ApertureOf needs the lips' inner edge");
  double x0 = inner_edge_mm[0].x, x1 = x0, y0 = inner_edge_mm[0].y, y1 = y0, z = 0;
  for (const gltf::Vec3& p : inner_edge_mm) {
    x0 = std::min<double>(x0, p.x);
    x1 = std::max<double>(x1, p.x);
    y0 = std::min<double>(y0, p.y);
    y1 = std::max<double>(y1, p.y);
    z += p.z;
  }
  MouthAperture a;
  a.centre_x = (x0 + x1) / 2;
  a.half_width = (x1 - x0) / 2;
  a.top = y1;
  a.bottom = y0;
  a.front_z = z / static_cast<double>(inner_edge_mm.size());
  return a;
}

double MouthLight(const gltf::Vec3& point_mm, const MouthAperture& aperture,
                  const MouthShadeOptions& options) {
  const double behind = aperture.front_z - point_mm.z;
  const double aside =
      std::max(0.0, std::abs(point_mm.x - aperture.centre_x) - aperture.half_width);
  const double beyond = std::max({0.0, point_mm.y - aperture.top, aperture.bottom - point_mm.y});
  const double depth = std::max(0.0, behind - options.clear_mm) + aside + beyond;
  const double falloff = options.falloff_mm + options.falloff_per_gap * aperture.gap();
  return options.floor + (1.0 - options.floor) * std::exp(-depth / std::max(falloff, 1e-6));
}

}  // namespace avp::avatar
